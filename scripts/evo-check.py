#!/usr/bin/env python3
"""Check vidloc's relative pose error (RPE) in metrics.json against evo, the reference tool.

Usage (evo from PyPI in a virtual environment outside the repository):

    python3 -m venv ~/.venvs/evo && ~/.venvs/evo/bin/pip install evo==1.38.1
    ~/.venvs/evo/bin/python scripts/evo-check.py OUT [TOLERANCE]

OUT is the output directory of `vidloc demo` or `vidloc eval` (it holds metrics.json and
<scene>/poses/, <scene>/evo/). For every scene and method in metrics.json's "rpe" section it runs
evo's RPE (evo.core.metrics.RPE, the code behind `evo_rpe`) on the per-sequence TUM logs with
`--delta 1 --delta_unit f` (per frame) and `--delta N --delta_unit f --all_pairs` (over 1 s, N as
recorded in metrics.json), pools the pair errors of all sequences and compares RMSE, median and
mean of the translation (trans_part, m) and rotation (angle_deg, degrees) errors with
metrics.json. It also runs evo on the concatenated logs <scene>/evo/<method>.txt against
<scene>/evo/gt.txt: evo then forms pairs across sequence boundaries too (its deltas are in frames,
not seconds); with those pairs, recognisable by the 100 s gap between sequences, left out, the
statistics must be the same again. Finally one `evo_rpe` command line is run and its RMSE compared
with the library's. Prints the largest difference of each kind; exits 1 when one exceeds
TOLERANCE (default 1e-6, in metres and degrees).
"""

import json
import os
import re
import subprocess
import sys

import numpy as np
from evo.core import metrics, sync
from evo.core.metrics import PoseRelation, Unit
from evo.tools import file_interface

GAP_S = 50.0  # half of vidloc's tum::SEQUENCE_GAP_S: a pair spanning more crosses a boundary


def slug(name):
    """vidloc's slug(): lower-case ASCII letters and digits, other runs as one '-'."""
    out = ""
    for c in name:
        if c.isascii() and c.isalnum():
            out += c.lower()
        elif out and not out.endswith("-"):
            out += "-"
    out = out.rstrip("-")
    return out or "method"


def rpe_errors(ref, est, delta, relation):
    """evo's RPE pair errors of est against ref, consecutive pairs Δ frames apart (all pairs)."""
    ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    rpe = metrics.RPE(relation, delta=delta, delta_unit=Unit.frames, all_pairs=True)
    rpe.process_data((ref, est))
    return ref, np.asarray(rpe.error, dtype=float)


def stats(errors):
    return {
        "rmse": float(np.sqrt(np.mean(errors**2))),
        "median": float(np.median(errors)),
        "mean": float(np.mean(errors)),
    }


def ours(block, kind):
    return {
        "rmse": block[f"{kind}_rmse_{'m' if kind == 'translation' else 'deg'}"],
        "median": block[f"{kind}_median_{'m' if kind == 'translation' else 'deg'}"],
        "mean": block[f"{kind}_mean_{'m' if kind == 'translation' else 'deg'}"],
    }


RELATIONS = {"translation": PoseRelation.translation_part, "rotation": PoseRelation.rotation_angle_deg}


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit(__doc__)
    out = sys.argv[1]
    tol = float(sys.argv[2]) if len(sys.argv) == 3 else 1e-6
    with open(os.path.join(out, "metrics.json")) as f:
        rpe = json.load(f).get("rpe")
    if not rpe:
        sys.exit(f"{out}/metrics.json: no 'rpe' section")
    worst = {"per-sequence logs": 0.0, "concatenated logs": 0.0}
    checked = 0
    cli_case = None
    for scene, methods in sorted(rpe.items()):
        sdir = os.path.join(out, slug(scene))
        for method, ours_block in sorted(methods.items()):
            seconds = ours_block["second_in_frames"]
            for label, key, delta_of in (
                ("per frame", "per_frame", lambda s: 1),
                ("over 1 s", "per_second", lambda s: seconds[s]),
            ):
                block = ours_block.get(key)
                for kind, relation in RELATIONS.items():
                    pooled = []
                    for seq in sorted(seconds):
                        gt = os.path.join(sdir, "poses", "groundtruth", f"{slug(seq)}.txt")
                        est = os.path.join(sdir, "poses", slug(method), f"{slug(seq)}.txt")
                        ref_t = file_interface.read_tum_trajectory_file(gt)
                        est_t = file_interface.read_tum_trajectory_file(est)
                        if est_t.num_poses <= delta_of(seq):
                            continue
                        _, e = rpe_errors(ref_t, est_t, delta_of(seq), relation)
                        pooled.append(e)
                        if cli_case is None and kind == "translation" and key == "per_frame":
                            cli_case = (gt, est, stats(e)["rmse"])
                    if not pooled:
                        if block is not None:
                            print(f"MISMATCH {scene} / {method} / {label}: evo finds no pairs")
                            worst["per-sequence logs"] = float("inf")
                        continue
                    evo = stats(np.concatenate(pooled))
                    mine = ours(block, kind)
                    diff = max(abs(evo[k] - mine[k]) for k in evo)
                    worst["per-sequence logs"] = max(worst["per-sequence logs"], diff)
                    checked += 1
                    print(
                        f"{scene:8} {method:28} {label:9} {kind:11} "
                        f"evo rmse {evo['rmse']:.6f} median {evo['median']:.6f} | "
                        f"vidloc rmse {mine['rmse']:.6f} median {mine['median']:.6f} | max diff {diff:.1e}"
                    )
                    # The concatenated logs: same pairs once the cross-boundary ones are dropped
                    # (only where every sequence uses the same Δ, as evo takes one Δ per run).
                    deltas = {delta_of(s) for s in seconds}
                    if len(deltas) == 1:
                        ref_c = file_interface.read_tum_trajectory_file(os.path.join(sdir, "evo", "gt.txt"))
                        est_c = file_interface.read_tum_trajectory_file(
                            os.path.join(sdir, "evo", f"{slug(method)}.txt")
                        )
                        (d,) = deltas
                        ref_a, e = rpe_errors(ref_c, est_c, d, relation)
                        t = ref_a.timestamps
                        inside = np.array([t[i + d] - t[i] < GAP_S for i in range(len(e))])
                        cat = stats(e[inside])
                        diff = max(abs(cat[k] - mine[k]) for k in cat)
                        worst["concatenated logs"] = max(worst["concatenated logs"], diff)
    if cli_case:
        gt, est, rmse = cli_case
        run = subprocess.run(
            [os.path.join(os.path.dirname(sys.executable), "evo_rpe"), "tum", gt, est,
             "--delta", "1", "--delta_unit", "f", "--all_pairs", "--pose_relation", "trans_part"],
            capture_output=True, text=True, check=True,
        )
        m = re.search(r"rmse\s+([0-9.eE+-]+)", run.stdout)
        cli = float(m.group(1)) if m else float("nan")
        print(f"evo_rpe command line on {est}: rmse {cli:.6f}, library {rmse:.6f}")
        worst["evo_rpe command line"] = abs(cli - rmse) if m else float("inf")
    print(f"{checked} statistics blocks checked")
    failed = False
    for what, d in worst.items():
        ok = d <= tol if what != "evo_rpe command line" else d <= 1e-4  # the CLI prints 6 digits
        failed |= not ok
        print(f"largest difference, {what}: {d:.2e} ({'ok' if ok else 'FAIL'})")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
