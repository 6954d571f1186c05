"""Golden outputs of torch.nn.LSTM(bidirectional=True, batch_first=True) for tests/lstm_parity.rs.

Run: /work/torchenv/bin/python crates/vidloc-nn/tests/golden/make_lstm.py
Writes lstm_bidir.json next to this script: the weights (PyTorch names), the input, the loss
weights, and — computed in float64 — the output, the scalar loss sum(out * loss_weights) and its
gradients with respect to the input and to every weight.
"""
import json
import os

import torch

torch.manual_seed(20170717)
B, T, D, H = 3, 7, 5, 4

lstm = torch.nn.LSTM(D, H, batch_first=True, bidirectional=True).double()
with torch.no_grad():
    for p in lstm.parameters():
        p.uniform_(-0.6, 0.6)
x = torch.randn(B, T, D, dtype=torch.float64, requires_grad=True)
loss_weights = torch.randn(B, T, 2 * H, dtype=torch.float64)

out, _ = lstm(x)
loss = (out * loss_weights).sum()
loss.backward()


def entry(t):
    t = t.detach()
    return {"shape": list(t.shape), "data": t.reshape(-1).tolist()}


golden = {"input": entry(x), "loss_weights": entry(loss_weights), "output": entry(out),
          "loss": loss.item(), "input_grad": entry(x.grad)}
for name, p in lstm.named_parameters():
    golden[name] = entry(p)
    golden[name + ".grad"] = entry(p.grad)

path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "lstm_bidir.json")
with open(path, "w") as f:
    json.dump(golden, f)
print("wrote", path, os.path.getsize(path), "bytes; params", [n for n, _ in lstm.named_parameters()])
