#!/usr/bin/env python3
"""Median translation error by position inside VidLoc's evaluation window.

Reads the `trajectory_<sequence>.csv` files that `vidloc experiment trajectories` (and the demo's
`street/trajectories/`) write — per frame the ground truth and the estimate at each T — and, for
one window length T, groups the frames that exactly one covering window predicts (windows start
at 0, T, 2T, ...; the last one is moved back to end at the last frame, and frames it shares with
its predecessor are averaged, so they are left out) by their position in the window.

Used to tell whether a head trained on clips of L frames uses the context past L when it is
evaluated on longer windows: if it does not, positions >= L are worse, not better.

    window_position.py DIR T [BUCKET]
"""
import csv
import glob
import math
import statistics
import sys


def windows(n, t):
    starts = list(range(0, n, t))
    starts[-1] = min(starts[-1], n - t)
    return sorted(set(starts))


def main():
    d, t = sys.argv[1], int(sys.argv[2])
    bucket = int(sys.argv[3]) if len(sys.argv) > 3 else 25
    by_bucket = {}
    for path in sorted(glob.glob(f"{d}/trajectory_*.csv")):
        rows = list(csv.DictReader(open(path)))
        n = len(rows)
        owners = {}
        for s in windows(n, t):
            for k in range(t):
                owners.setdefault(s + k, []).append(k)
        for i, r in enumerate(rows):
            if len(owners[i]) != 1 or not r[f"t{t}_x"]:
                continue
            e = math.dist(
                [float(r[f"gt_{a}"]) for a in "xyz"],
                [float(r[f"t{t}_{a}"]) for a in "xyz"],
            )
            by_bucket.setdefault(owners[i][0] // bucket, []).append(e)
    print(f"T={t}: median translation error by position in the window ({d})")
    for b in sorted(by_bucket):
        e = by_bucket[b]
        print(f"  positions {b * bucket:3d}-{b * bucket + bucket - 1:3d}: {statistics.median(e):6.2f} m ({len(e)} frames)")


if __name__ == "__main__":
    main()
