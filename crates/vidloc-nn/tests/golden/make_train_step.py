"""Golden loss and gradients of one VidLoc training step, for tests/train_parity.rs.

Run: /work/torchenv/bin/python crates/vidloc-nn/tests/golden/make_train_step.py

Model (float64, train mode, no dropout): peer-bench SmallCNN with the backbone goldens' weights
(tests/golden/backbone/small_cnn_bf16.pth, shared so that no second copy is stored) applied to
every frame of clips [B=2, T=3, 3, 16, 16] → [B, T, 256] → torch.nn.LSTM(256, 4,
bidirectional=True, batch_first=True) → Linear(8, 7) → quaternion part divided by its norm.
Loss: sum over t of a1*|x - x_hat| + a2*|q - q_hat| (Euclidean norms), divided by B.

Writes train_step.json: input, targets, LSTM/Linear weights (rounded to 4 decimals so both sides
parse identical float32 values), the loss, the gradients of every head parameter, and for every
backbone tensor its gradient's sum (values at 7 significant digits), L2 norm and every 211th element (the full backbone gradients
would be 2 MB).
"""
import json
import os

import torch

HERE = os.path.dirname(os.path.abspath(__file__))
import sys  # noqa: E402

sys.path.insert(0, os.path.join(HERE, "../../../../../shared/peer-bench"))
from models import SmallCNN  # noqa: E402

torch.manual_seed(3)
B, T, H = 2, 3, 4
A1, A2 = 1.0, 3.0
STRIDE = 211


def r4(t):
    return torch.round(t * 10000) / 10000


small = SmallCNN()
state = torch.load(os.path.join(HERE, "backbone", "small_cnn_bf16.pth"))
small.load_state_dict({k: v.float() for k, v in state.items()})
small = small.double().train()

lstm = torch.nn.LSTM(256, H, batch_first=True, bidirectional=True).double()
fc = torch.nn.Linear(2 * H, 7).double()
with torch.no_grad():
    for p in list(lstm.parameters()) + list(fc.parameters()):
        p.copy_(r4(torch.empty_like(p).uniform_(-0.4, 0.4)))

x = r4(torch.randn(B, T, 3, 16, 16, dtype=torch.float64))
tx = r4(torch.randn(B, T, 3, dtype=torch.float64))
tq = torch.randn(B, T, 4, dtype=torch.float64)
tq = tq / tq.norm(dim=-1, keepdim=True)
tq = torch.where(tq[..., :1] < 0, -tq, tq)
target = r4(torch.cat([tx, tq], dim=-1))

feat = small(x.reshape(B * T, 3, 16, 16)).reshape(B, T, 256)
seq, _ = lstm(feat)
raw = fc(seq)
pred = torch.cat([raw[..., :3], raw[..., 3:] / raw[..., 3:].norm(dim=-1, keepdim=True)], dim=-1)
loss = (A1 * (pred[..., :3] - target[..., :3]).norm(dim=-1)
        + A2 * (pred[..., 3:] - target[..., 3:]).norm(dim=-1)).sum() / B
loss.backward()


def g7(values):
    """Seven significant digits: float32 precision, a third of the JSON size."""
    return [float("%.7g" % v) for v in values]


def entry(t):
    t = t.detach()
    return {"shape": list(t.shape), "data": g7(t.reshape(-1).tolist())}


golden = {"input": entry(x), "target": entry(target), "loss": loss.item(), "alpha": [A1, A2],
          "prediction": entry(pred), "stride": STRIDE}
for name, p in lstm.named_parameters():
    golden["lstm." + name] = entry(p)
    golden["lstm." + name + ".grad"] = entry(p.grad)
for name, p in fc.named_parameters():
    golden["fc." + name] = entry(p)
    golden["fc." + name + ".grad"] = entry(p.grad)
summary = {}
for name, p in small.named_parameters():
    g = p.grad.reshape(-1)
    summary[name] = {"sum": g.sum().item(), "norm": g.norm().item(), "sampled": g7(g[::STRIDE].tolist())}
golden["backbone_grads"] = summary

path = os.path.join(HERE, "train_step.json")
with open(path, "w") as f:
    json.dump(golden, f)
print("wrote", path, os.path.getsize(path), "bytes; loss", loss.item())
