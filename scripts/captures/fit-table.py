#!/usr/bin/env python3
"""The table of docs/own-captures.md from `vidloc fit` outputs: one row per capture with the
median errors of every method (from OUT/<capture>/eval/metrics.json, full precision), each run's
training time (OUT/<capture>/fit.json), and whether VidLoc (RGB) meets the bar the project holds
it to: median rotation below PoseNet's, median translation at most 5 % above PoseNet's.

usage: fit-table.py OUT CAPTURE [CAPTURE ...]
"""
import json
import os
import sys

METHODS = ["Mean pose", "PoseNet (RGB)", "Smoothing baseline (RGB)", "VidLoc (RGB)", "VidLoc (RGB-D)"]


def main():
    out, captures = sys.argv[1], sys.argv[2:]
    header = ["capture", "train / test", "unit"] + METHODS + ["training (s): PoseNet / VidLoc", "VidLoc vs PoseNet"]
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for c in captures:
        metrics = json.load(open(os.path.join(out, c, "eval", "metrics.json")))
        fit = json.load(open(os.path.join(out, c, "fit.json")))
        (scene, m), = metrics["scenes"].items()
        unit = "units" if "units" in fit["table"].split("\n")[2] else "m"
        cells = []
        for name in METHODS:
            v = m.get(name)
            cells.append("—" if v is None else f"{v['median_translation_m']:.3f} {unit}, {v['median_rotation_deg']:.2f}°")
        secs = {r["name"]: r["train_seconds"] for r in fit["runs"]}
        pn, vl = m["PoseNet (RGB)"], m["VidLoc (RGB)"]
        ok_r = vl["median_rotation_deg"] < pn["median_rotation_deg"]
        ratio = vl["median_translation_m"] / pn["median_translation_m"]
        verdict = ("meets" if ok_r and ratio <= 1.05 else "misses") + \
            f" (rotation {vl['median_rotation_deg'] / pn['median_rotation_deg']:.2f}×, translation {ratio:.2f}×)"
        row = [c, f"{fit['train_frames']} / {fit['test_frames']}", unit] + cells + \
            [f"{secs.get('posenet', 0):.0f} / {secs.get('vidloc', 0):.0f}", verdict]
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
