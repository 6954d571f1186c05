"""PyTorch reference for EfficientNet-Lite0 on the fixture photos (not run by CI; the Rust test
tests/classify_efficientnet.rs checks classes, and its numbers are compared against this output
by hand in the report). Usage:
    /work/torchenv/bin/python crates/vidloc-nn/tests/golden/backbone/efficientnet_reference.py \
        .weights/efficientnet-lite0-57934424.pth ../shared/fixtures/imagenet-photos/*.png
Prints the top-5 ImageNet classes and logits for two preprocessings: resize shorter side to 256
then centre-crop 224, and direct resize to 224x224 (bilinear), both (x - 127) / 128 on 0..255.
"""
import sys

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

STAGES = [(1, 3, 1, 1, 16), (2, 3, 2, 6, 24), (2, 5, 2, 6, 40), (3, 3, 2, 6, 80),
          (3, 5, 1, 6, 112), (4, 5, 2, 6, 192), (1, 3, 1, 6, 320)]


def same_pad(x, k, s):
    ih, iw = x.shape[-2:]
    ph = max((-(-ih // s) - 1) * s + k - ih, 0)
    pw = max((-(-iw // s) - 1) * s + k - iw, 0)
    return F.pad(x, [pw // 2, pw - pw // 2, ph // 2, ph - ph // 2])


def conv_bn(sd, x, conv, bn, k, s, groups=1, act=True):
    x = F.conv2d(same_pad(x, k, s), sd[conv + ".weight"], stride=s, groups=groups)
    x = F.batch_norm(x, sd[bn + ".running_mean"], sd[bn + ".running_var"], sd[bn + ".weight"], sd[bn + ".bias"],
                     False, 0.0, 1e-3)
    return F.relu6(x) if act else x


def forward(sd, x):
    x = conv_bn(sd, x, "_conv_stem", "_bn0", 3, 2)
    i, c_in = 0, 32
    for reps, k, s0, e, c_out in STAGES:
        for r in range(reps):
            s = s0 if r == 0 else 1
            p = f"_blocks.{i}"
            h = x
            if e != 1:
                h = conv_bn(sd, h, p + "._expand_conv", p + "._bn0", 1, 1)
            h = conv_bn(sd, h, p + "._depthwise_conv", p + "._bn1", k, s, groups=h.shape[1])
            h = conv_bn(sd, h, p + "._project_conv", p + "._bn2", 1, 1, act=False)
            x = h + x if (s == 1 and c_in == c_out) else h
            i, c_in = i + 1, c_out
    x = conv_bn(sd, x, "_conv_head", "_bn1", 1, 1)
    return F.linear(x.mean(dim=(2, 3)), sd["_fc.weight"], sd["_fc.bias"])


def prep(img, mode):
    if mode == "resize256_crop224":
        w, h = img.size
        sc = 256 / min(w, h)
        img = img.resize((round(w * sc), round(h * sc)), Image.BILINEAR)
        w, h = img.size
        l, t = (w - 224) // 2, (h - 224) // 2
        img = img.crop((l, t, l + 224, t + 224))
    else:
        img = img.resize((224, 224), Image.BILINEAR)
    a = (np.asarray(img, dtype=np.float32) - 127.0) / 128.0
    return torch.from_numpy(a).permute(2, 0, 1)[None]


def main():
    sd = torch.load(sys.argv[1], map_location="cpu", weights_only=False)
    for path in sys.argv[2:]:
        img = Image.open(path).convert("RGB")
        for mode in ["resize256_crop224", "resize224"]:
            with torch.no_grad():
                logits = forward(sd, prep(img, mode))[0]
            top = torch.topk(logits, 5)
            print(path.split("/")[-1], mode, [(int(i), round(float(v), 3)) for v, i in zip(top.values, top.indices)])


if __name__ == "__main__":
    main()
