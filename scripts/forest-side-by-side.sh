#!/usr/bin/env bash
# The SCoRe Forest side by side with the patched C++ reference (ISUE/relocforests, see
# ../shared/peer-bench/relocforests/README.md for its build) on the same frames: one synthetic
# room at 160×120 (4 walks of 150 frames; 3 train / 1 test), exported to TUM folders, trained and
# evaluated by both, one after the other, at two settings:
#   same     — both at the same trees / depth / frames / pixels / candidates / hypotheses / batch
#              / inlier threshold (relocforests' defaults, except 1000 growth pixels per frame)
#   defaults — each at its own defaults (relocforests: 5000 pixels, 5 candidates; vidloc: 5000
#              pixels, 16 candidates, leaves refilled with every pixel)
# Prints one markdown table per setting (accuracy over all test frames, a frame without an
# estimate = ∞; training wall and CPU seconds; localization ms per frame) and keeps every output
# under OUT. Run it on a quiet machine: the times are the point.
#
# Usage: RELOC_BIN=<build>/relocforests_example scripts/forest-side-by-side.sh OUT [same|defaults|both]
# Env: VIDLOC (binary; default target/release/vidloc), PEER (the peer-bench relocforests folder),
#      SEED (scene seed, 2), THREADS (vidloc's threads; default all: relocforests uses 1).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VIDLOC="${VIDLOC:-$ROOT/target/release/vidloc}"
PEER="${PEER:-$ROOT/../shared/peer-bench/relocforests}"
RELOC_BIN="${RELOC_BIN:?set RELOC_BIN to the built relocforests_example}"
SEED="${SEED:-2}"
if [ $# -lt 1 ]; then sed -n 2,17p "$0"; exit 2; fi
OUT="$1"; WHICH="${2:-both}"
mkdir -p "$OUT"; OUT="$(cd "$OUT" && pwd)"
[ -n "${THREADS:-}" ] && export RAYON_NUM_THREADS="$THREADS"

# 160×120: 7-Scenes' 585 px focal length × 160/640; probe offsets 130 pixel·metres × 160/640.
INTRINSICS=(--fx 146.25 --fy 146.25 --cx 79.5 --cy 59.5 --depth-factor 5000 --offset-max 33)

if [ ! -d "$OUT/room" ]; then
  "$VIDLOC" synth --scene room --sequences 4 --frames 150 --width 160 --height 120 \
    --seed "$SEED" --quiet --out "$OUT/room"
fi
if [ ! -d "$OUT/tum" ]; then
  "$VIDLOC" dataset export --format tum --out "$OUT/tum" "$OUT/room"
fi
TRAIN="$(find "$OUT/tum" -mindepth 1 -maxdepth 1 -type d -name '*train*' | head -1)"
TEST="$(find "$OUT/tum" -mindepth 1 -maxdepth 1 -type d -name '*test*' | head -1)"
[ -d "$TRAIN" ] && [ -d "$TEST" ] || { echo "no train/test TUM folders under $OUT/tum" >&2; exit 2; }

# Wall and CPU (user + system) seconds of a command, appended to $1 as "wall cpu".
timed() {
  local file="$1"; shift
  /usr/bin/time -f "%e %U %S" -o "$file.raw" "$@"
  awk '{ printf "%s %.2f\n", $1, $2 + $3 }' "$file.raw" > "$file"
}

run_setting() {
  local name="$1" dir="$OUT/$1"; shift
  local -a theirs ours_train ours_eval
  case "$name" in
    same)
      theirs=(--trees 5 --max-depth 16 --frames-per-tree 500 --pixels-per-frame 1000 --candidates 5
              --k-init 1024 --batch 500 --inlier-thresh 0.1)
      ours_train=(--trees 5 --depth 16 --frames-per-tree 500 --pixels-per-frame 1000 --features-per-node 5)
      ours_eval=(--hypotheses 1024 --batch-size 500 --inlier-threshold-m 0.1) ;;
    defaults)
      theirs=(); ours_train=(); ours_eval=() ;;
  esac
  mkdir -p "$dir"
  echo "== $name: relocforests" >&2
  # What the peer's run.sh does, with training and test timed apart.
  python3 "$PEER/associate.py" "$TRAIN/" --max-diff 0.02 -o "$dir/assoc_train.txt"
  python3 "$PEER/associate.py" "$TEST/" --max-diff 0.02 -o "$dir/assoc_test.txt"
  timed "$dir/theirs_train.time" "$RELOC_BIN" "$TRAIN/" train "$dir/theirs.rf" --assoc "$dir/assoc_train.txt" \
    "${INTRINSICS[@]}" --seed 1 --fix-bugs "${theirs[@]}" > "$dir/theirs_train.log" 2>&1
  grep -q "Is forest valid:1" "$dir/theirs_train.log" || { echo "relocforests training failed: $dir/theirs_train.log" >&2; exit 1; }
  timed "$dir/theirs_test.time" "$RELOC_BIN" "$TEST/" test "$dir/theirs.rf" --assoc "$dir/assoc_test.txt" \
    --results "$dir/theirs_results.txt" --poses "$dir/theirs_poses.txt" \
    "${INTRINSICS[@]}" --seed 1 --fix-bugs "${theirs[@]}" > "$dir/theirs_test.log" 2>&1
  echo "== $name: vidloc forest" >&2
  timed "$dir/ours_train.time" "$VIDLOC" forest train --data "$OUT/room" --output "$dir/ours.forest" \
    --seed 1 "${ours_train[@]}" > "$dir/ours_train.log" 2>&1
  timed "$dir/ours_eval.time" "$VIDLOC" forest eval --model "$dir/ours.forest" --data "$OUT/room" \
    --out "$dir/ours_eval" --seed 1 "${ours_eval[@]}" > "$dir/ours_eval.log" 2>&1
  python3 - "$dir" "$name" <<'EOF'
import json, math, pathlib, statistics, sys
d, name = pathlib.Path(sys.argv[1]), sys.argv[2]
def wall_cpu(f):
    w, c = open(d / f).read().split()
    return float(w), float(c)
# relocforests: per-frame lines "frame idx timestamp time_s t_err_m r_err_deg ..."; a frame
# without an estimate has t_err = r_err = inf.
frames = []
for line in open(d / "theirs_results.txt"):
    p = line.split()
    if p and p[0] == "frame":
        frames.append((1000.0 * float(p[3]), float(p[4]), float(p[5])))
def share(rows, cm, deg):
    return 100.0 * sum(1 for _, t, r in rows if t <= cm / 100 and r <= deg) / len(rows)
def med(v):
    return statistics.median(v) if v else math.inf
t_theirs = [t for _, t, _ in frames]
r_theirs = [r for _, _, r in frames]
none_theirs = sum(1 for t in t_theirs if not math.isfinite(t))
ms_theirs = med([ms for ms, t, _ in frames])
m = json.load(open(d / "ours_eval" / "metrics.json"))
ours = next(iter(next(iter(m["scenes"].values())).values()))
tw, tc = wall_cpu("ours_train.time")
theirs_wall, theirs_cpu = wall_cpu("theirs_train.time")
rows = [
    ("test frames without an estimate", f"{ours['frames_without_estimate']} / {ours['frames']}", f"{none_theirs} / {len(frames)}"),
    ("within 5 cm / 5° (all frames)", f"{ours['pct_5cm_5deg']:.1f} %", f"{share(frames, 5, 5):.1f} %"),
    ("within 2 cm / 2° (all frames)", f"{ours['pct_2cm_2deg']:.1f} %", f"{share(frames, 2, 2):.1f} %"),
    ("median error (all frames)", f"{100 * ours['median_translation_m']:.2f} cm / {ours['median_rotation_deg']:.2f}°",
     f"{100 * med(t_theirs):.2f} cm / {med(r_theirs):.2f}°"),
    ("training, wall", f"{tw:.1f} s ({tc:.1f} s CPU)", f"{theirs_wall:.1f} s ({theirs_cpu:.1f} s CPU)"),
    ("localization per frame, median", f"{ours['test_ms_per_frame_median']:.1f} ms", f"{ms_theirs:.1f} ms"),
]
print(f"\n### {name}\n\n| | vidloc forest | relocforests |\n|---|---|---|")
for r in rows:
    print(f"| {r[0]} | {r[1]} | {r[2]} |")
EOF
}

case "$WHICH" in
  same|defaults) run_setting "$WHICH" ;;
  both) run_setting same; run_setting defaults ;;
  *) echo "setting must be same, defaults or both" >&2; exit 2 ;;
esac
