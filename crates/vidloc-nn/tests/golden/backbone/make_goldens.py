"""Golden fixtures for the backbone parity tests (tests/backbone_parity.rs).

Run with the dev machine's PyTorch venv (CI has no torch; the tests only read the outputs):
    /work/torchenv/bin/python crates/vidloc-nn/tests/golden/backbone/make_goldens.py

Writes, next to this script:
  googlenet_w0125.safetensors  GoogLeNet at width 1/8 (channels round(c/8), at least 1), seeded
                               random weights incl. BatchNorm statistics, under torchvision's names,
                               plus fc.* / aux1.* / num_batches_tracked that a loader must ignore.
  small_cnn_bf16.pth           peer-bench SmallCNN, seeded weights rounded to bfloat16 and saved
                               as bfloat16 with torch.save (zip format) to stay small.
  io.safetensors               inputs and outputs: {googlenet,small}_{input,eval,train}; "eval" is
                               model.eval() (running statistics), "train" model.train() (batch
                               statistics), computed in float64 and stored as float32.
The GoogLeNet class below is peer-bench models.py's GoogLeNetFeatures with a width multiplier;
its parameter names are asserted equal to torchvision.models.googlenet's (minus fc/aux).
"""
import os
import sys

import torch
import torch.nn as nn
import torch.nn.functional as F
import torchvision
from safetensors.torch import save_file

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "../../../../../../shared/peer-bench"))
from models import BasicConv2d, SmallCNN  # noqa: E402


def scale(c, m):
    return max(1, int(round(c * m)))


class Inception(nn.Module):
    def __init__(s, i, c1, c3r, c3, c5r, c5, pp):
        super().__init__()
        s.branch1 = BasicConv2d(i, c1, kernel_size=1)
        s.branch2 = nn.Sequential(BasicConv2d(i, c3r, kernel_size=1), BasicConv2d(c3r, c3, kernel_size=3, padding=1))
        s.branch3 = nn.Sequential(BasicConv2d(i, c5r, kernel_size=1), BasicConv2d(c5r, c5, kernel_size=3, padding=1))
        s.branch4 = nn.Sequential(nn.MaxPool2d(3, stride=1, padding=1, ceil_mode=True), BasicConv2d(i, pp, kernel_size=1))
        s.out = c1 + c3 + c5 + pp

    def forward(s, x):
        return torch.cat([s.branch1(x), s.branch2(x), s.branch3(x), s.branch4(x)], 1)


WIDTHS = {
    "inception3a": [64, 96, 128, 16, 32, 32],
    "inception3b": [128, 128, 192, 32, 96, 64],
    "inception4a": [192, 96, 208, 16, 48, 64],
    "inception4b": [160, 112, 224, 24, 64, 64],
    "inception4c": [128, 128, 256, 24, 64, 64],
    "inception4d": [112, 144, 288, 32, 64, 64],
    "inception4e": [256, 160, 320, 32, 128, 128],
    "inception5a": [256, 160, 320, 32, 128, 128],
    "inception5b": [384, 192, 384, 48, 128, 128],
}


class GoogLeNetScaled(nn.Module):
    def __init__(s, m, in_ch=3):
        super().__init__()
        c64, c192 = scale(64, m), scale(192, m)
        s.conv1 = BasicConv2d(in_ch, c64, kernel_size=7, stride=2, padding=3)
        s.maxpool1 = nn.MaxPool2d(3, stride=2, ceil_mode=True)
        s.conv2 = BasicConv2d(c64, c64, kernel_size=1)
        s.conv3 = BasicConv2d(c64, c192, kernel_size=3, padding=1)
        s.maxpool2 = nn.MaxPool2d(3, stride=2, ceil_mode=True)
        c = c192
        for name, w in WIDTHS.items():
            block = Inception(c, *[scale(x, m) for x in w])
            setattr(s, name, block)
            c = block.out
        s.maxpool3 = nn.MaxPool2d(3, stride=2, ceil_mode=True)
        s.maxpool4 = nn.MaxPool2d(2, stride=2, ceil_mode=True)

    def forward(s, x):
        x = s.maxpool1(s.conv1(x)); x = s.conv3(s.conv2(x)); x = s.maxpool2(x)
        x = s.inception3b(s.inception3a(x)); x = s.maxpool3(x)
        for n in ["inception4a", "inception4b", "inception4c", "inception4d", "inception4e"]:
            x = getattr(s, n)(x)
        x = s.maxpool4(x); x = s.inception5b(s.inception5a(x))
        return x.mean(dim=(2, 3))


def randomize(model, gen):
    """Non-trivial weights and BatchNorm statistics so that eval and train mode differ."""
    with torch.no_grad():
        for mod in model.modules():
            if isinstance(mod, nn.Conv2d):
                fan_in = mod.weight[0].numel()
                mod.weight.copy_(torch.randn(mod.weight.shape, generator=gen) * (2.0 / fan_in) ** 0.5)
            elif isinstance(mod, nn.BatchNorm2d):
                n = mod.num_features
                mod.weight.copy_(1.0 + 0.2 * torch.randn(n, generator=gen))
                mod.bias.copy_(0.1 * torch.randn(n, generator=gen))
                mod.running_mean.copy_(0.2 * torch.randn(n, generator=gen))
                mod.running_var.copy_(0.5 + torch.rand(n, generator=gen))


def outputs(model, x, label):
    """Eval- and train-mode features computed in float64 (the reference truth: float32 rounding
    through train-mode BatchNorm of a near-constant channel can reach 1e-4 on its own), stored as
    float32. Prints PyTorch's own float32 error for comparison with ours."""
    state = {k: v.clone() for k, v in model.state_dict().items()}
    result = []
    for train in (False, True):
        per_dtype = {}
        for dtype in (torch.float64, torch.float32):
            model.load_state_dict(state)
            model.to(dtype).train(train)
            with torch.no_grad():
                per_dtype[dtype] = model(x.to(dtype)).double()
        err = (per_dtype[torch.float32] - per_dtype[torch.float64]).abs().max().item()
        print(f"{label} {'train' if train else 'eval'}: pytorch float32 vs float64 max abs diff {err:.3e}")
        result.append(per_dtype[torch.float64].float())
    model.load_state_dict(state)
    model.float().eval()
    return result


def main():
    torch.manual_seed(0)
    gen = torch.Generator().manual_seed(1234)
    io = {}

    g = GoogLeNetScaled(1 / 8)
    randomize(g, gen)
    sd = {k: v.contiguous() for k, v in g.state_dict().items()}
    tv = set(torchvision.models.googlenet(weights=None, aux_logits=False, init_weights=False).state_dict())
    ours = set(sd)
    assert ours == {k for k in tv if not k.startswith("fc.")}, sorted(ours ^ tv)
    # Tensors a torchvision checkpoint carries that the backbone must ignore.
    sd["fc.weight"] = torch.randn(10, scale(1024, 1 / 8), generator=gen)
    sd["fc.bias"] = torch.randn(10, generator=gen)
    sd["aux1.conv.conv.weight"] = torch.randn(4, 4, 1, 1, generator=gen)
    save_file(sd, os.path.join(HERE, "googlenet_w0125.safetensors"))
    x = torch.randn(2, 3, 96, 96, generator=gen)
    io["googlenet_input"] = x
    io["googlenet_eval"], io["googlenet_train"] = outputs(g, x, "googlenet")

    s = SmallCNN()
    randomize(s, gen)
    with torch.no_grad():
        for p in list(s.parameters()) + [b for n, b in s.named_buffers() if "running" in n]:
            p.copy_(p.to(torch.bfloat16).to(torch.float32))
    small_sd = {k: (v.to(torch.bfloat16) if v.is_floating_point() else v) for k, v in s.state_dict().items()}
    torch.save(small_sd, os.path.join(HERE, "small_cnn_bf16.pth"))
    x = torch.randn(2, 3, 40, 40, generator=gen)
    io["small_input"] = x
    io["small_eval"], io["small_train"] = outputs(s, x, "small")

    save_file({k: v.contiguous() for k, v in io.items()}, os.path.join(HERE, "io.safetensors"))
    for k, v in io.items():
        print(k, tuple(v.shape), float(v.abs().mean()))


if __name__ == "__main__":
    main()
