#!/usr/bin/env python3
"""The trivial baseline on a TUM root with TrainSplit.txt / TestSplit.txt: predict, for every
test frame, the mean training pose (mean camera position; eigenvector mean of the quaternions,
by power iteration on sum q qᵀ). Ground truth is interpolated at the colour timestamps (linear
position, normalised linear quaternion blend between the two bracketing samples, which are
10 ms apart). Writes OUT/<sequence>.txt TUM pose logs that `vidloc eval --poses
"Mean pose=OUT"` reads as one more method.

usage: tum-mean-pose.py ROOT OUT
"""
import math
import os
import sys


def rows(path):
    with open(path) as f:
        return [list(map(float, l.split()[:8])) if not l.startswith("#") else None
                for l in f if l.strip()]


def stamps(path):
    with open(path) as f:
        return [float(l.split()[0]) for l in f if l.strip() and not l.startswith("#")]


def gt_at(gt, t):
    lo, hi = 0, len(gt) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if gt[mid][0] <= t:
            lo = mid
        else:
            hi = mid
    a, b = gt[lo], gt[hi]
    s = 0.0 if b[0] == a[0] else min(max((t - a[0]) / (b[0] - a[0]), 0.0), 1.0)
    p = [a[i] + s * (b[i] - a[i]) for i in (1, 2, 3)]
    qa, qb = a[4:8], b[4:8]
    if sum(x * y for x, y in zip(qa, qb)) < 0:
        qb = [-x for x in qb]
    q = [x + s * (y - x) for x, y in zip(qa, qb)]
    n = math.sqrt(sum(x * x for x in q))
    return p, [x / n for x in q]


def main():
    root, out = sys.argv[1], sys.argv[2]
    split = {n: open(os.path.join(root, f)).read().split() for n, f in
             [("train", "TrainSplit.txt"), ("test", "TestSplit.txt")]}
    positions, quats = [], []
    for seq in split["train"]:
        gt = [r for r in rows(os.path.join(root, seq, "groundtruth.txt")) if r]
        for t in stamps(os.path.join(root, seq, "rgb.txt")):
            p, q = gt_at(gt, t)
            positions.append(p)
            quats.append(q)
    mean_p = [sum(p[i] for p in positions) / len(positions) for i in range(3)]
    m = [[sum(q[i] * q[j] for q in quats) for j in range(4)] for i in range(4)]
    v = quats[0][:]
    for _ in range(200):
        w = [sum(m[i][j] * v[j] for j in range(4)) for i in range(4)]
        n = math.sqrt(sum(x * x for x in w))
        v = [x / n for x in w]
    os.makedirs(out, exist_ok=True)
    for seq in split["test"]:
        # vidloc eval looks for <slug of the sequence name>.txt: lower case, "-" for the rest.
        slug = "".join(c.lower() if c.isalnum() else "-" for c in seq)
        with open(os.path.join(out, f"{slug}.txt"), "w") as f:
            for t in stamps(os.path.join(root, seq, "rgb.txt")):
                f.write(f"{t:.6f} {mean_p[0]:.6f} {mean_p[1]:.6f} {mean_p[2]:.6f} "
                        f"{v[0]:.6f} {v[1]:.6f} {v[2]:.6f} {v[3]:.6f}\n")
    print(f"mean of {len(positions)} training frames: position {mean_p}, quaternion xyzw {v}")


if __name__ == "__main__":
    main()
