#!/usr/bin/env python3
"""Cut one TUM RGB-D sequence into chunks of about CHUNK_S seconds, as a TUM root that vidloc
reads directly: one sequence directory per chunk (rgb.txt / depth.txt listing the original
images by absolute path, the whole groundtruth.txt), and TrainSplit.txt / TestSplit.txt with
every TEST_EVERY-th chunk (the 3rd, 6th, ...) in the test split (a last chunk shorter than
half a chunk joins the one before it). Nothing is copied or resized:
vidloc decodes and downscales the frames once into its cache (data.resize).

usage: tum-chunks.py SEQUENCE_DIR OUT_ROOT [CHUNK_S=2.0] [TEST_EVERY=3]
The chunk directories are named <OUT_ROOT name>_cNN, so a root named fr1_rpy selects the
documented freiburg1 colour camera.
"""
import os
import sys


def entries(path):
    out = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line and not line.startswith("#"):
                t, name = line.split()[:2]
                out.append((float(t), name))
    return sorted(out)


def main():
    src, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    chunk_s = float(sys.argv[3]) if len(sys.argv) > 3 else 2.0
    test_every = int(sys.argv[4]) if len(sys.argv) > 4 else 3
    rgb = entries(os.path.join(src, "rgb.txt"))
    depth = entries(os.path.join(src, "depth.txt"))
    gt = open(os.path.join(src, "groundtruth.txt")).read()
    t0 = rgb[0][0]
    chunks = {}
    for t, name in rgb:
        chunks.setdefault(int((t - t0) // chunk_s), []).append((t, name))
    # A last chunk shorter than half a chunk joins the one before it.
    last = max(chunks)
    if last > 0 and chunks[last][-1][0] - chunks[last][0][0] < chunk_s / 2:
        chunks[last - 1] += chunks.pop(last)
    base = os.path.basename(out.rstrip("/"))
    train, test = [], []
    os.makedirs(out, exist_ok=True)
    for k in sorted(chunks):
        frames = chunks[k]
        name = f"{base}_c{k:02d}"
        d = os.path.join(out, name)
        os.makedirs(d, exist_ok=True)
        lo, hi = frames[0][0] - 0.05, frames[-1][0] + 0.05
        with open(os.path.join(d, "rgb.txt"), "w") as f:
            f.writelines(f"{t:.6f} {os.path.join(src, n)}\n" for t, n in frames)
        with open(os.path.join(d, "depth.txt"), "w") as f:
            f.writelines(f"{t:.6f} {os.path.join(src, n)}\n" for t, n in depth if lo <= t <= hi)
        with open(os.path.join(d, "groundtruth.txt"), "w") as f:
            f.write(gt)
        (test if (k + 1) % test_every == 0 else train).append(name)
        print(f"{name}: {len(frames)} frames, {frames[0][0] - t0:.2f}..{frames[-1][0] - t0:.2f} s")
    for fname, names in [("TrainSplit.txt", train), ("TestSplit.txt", test)]:
        with open(os.path.join(out, fname), "w") as f:
            f.writelines(n + "\n" for n in names)
    print(f"train: {' '.join(train)}\ntest: {' '.join(test)}")


if __name__ == "__main__":
    main()
