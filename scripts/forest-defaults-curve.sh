#!/usr/bin/env bash
# The forest's accuracy/time curve at its defaults but the swept split settings, on the room of
# scripts/forest-side-by-side.sh (160×120, 4 walks of 150 frames, seed 2; 450 train / 150 test):
# for each "CANDIDATES:PIXELS" point, `vidloc forest train --features-per-node CANDIDATES
# --pixels-per-frame PIXELS` (everything else at its default) and `vidloc forest eval` at its
# defaults. Prints one markdown row per point (training wall and CPU seconds, localization ms per
# frame, accuracy over all test frames) and keeps every output under OUT. It picks the default
# split settings (docs/forest.md, "The split candidates").
#
# Usage: scripts/forest-defaults-curve.sh OUT [CANDIDATES:PIXELS ...]   (default: 16:5000 32:5000 128:5000)
# Env: VIDLOC (binary; default target/release/vidloc), SEED (scene seed, 2), FRAMES (frames per
#      walk, 150; the CLI test's harder walk is SEED=3 FRAMES=200).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VIDLOC="${VIDLOC:-$ROOT/target/release/vidloc}"
SEED="${SEED:-2}"
FRAMES="${FRAMES:-150}"
if [ $# -lt 1 ]; then sed -n 2,12p "$0"; exit 2; fi
OUT="$1"; shift
POINTS=("$@"); [ ${#POINTS[@]} -gt 0 ] || POINTS=(16:5000 32:5000 128:5000)
mkdir -p "$OUT"; OUT="$(cd "$OUT" && pwd)"
if [ ! -d "$OUT/room" ]; then
  "$VIDLOC" synth --scene room --sequences 4 --frames "$FRAMES" --width 160 --height 120 \
    --seed "$SEED" --quiet --out "$OUT/room"
fi

echo "| candidates | pixels per frame | training wall (CPU) | localization ms/frame (median) | within 5 cm / 5° | within 2 cm / 2° | median error | load (1 min) |"
echo "|---|---|---|---|---|---|---|---|"
for point in "${POINTS[@]}"; do
  candidates="${point%%:*}"; pixels="${point##*:}"; dir="$OUT/c${candidates}_p${pixels}"
  mkdir -p "$dir"
  load="$(cut -d' ' -f1 /proc/loadavg)"
  /usr/bin/time -f "%e %U %S" -o "$dir/train.time" "$VIDLOC" forest train --data "$OUT/room" \
    --output "$dir/ours.forest" --seed 1 --features-per-node "$candidates" --pixels-per-frame "$pixels" \
    > "$dir/train.log" 2>&1
  "$VIDLOC" forest eval --model "$dir/ours.forest" --data "$OUT/room" --out "$dir/eval" --seed 1 \
    > "$dir/eval.log" 2>&1
  python3 - "$dir" "$candidates" "$pixels" "$load" <<'EOF'
import json, pathlib, sys
d, candidates, pixels, load = pathlib.Path(sys.argv[1]), *sys.argv[2:]
wall, user, system = map(float, open(d / "train.time").read().split()[-3:])
m = json.load(open(d / "eval" / "metrics.json"))
o = next(iter(next(iter(m["scenes"].values())).values()))
print(f"| {candidates} | {pixels} | {wall:.1f} s ({user + system:.1f} s) | {o['test_ms_per_frame_median']:.1f} "
      f"| {o['pct_5cm_5deg']:.1f} % | {o['pct_2cm_2deg']:.1f} % "
      f"| {100 * o['median_translation_m']:.2f} cm / {o['median_rotation_deg']:.2f}° | {load} |")
EOF
done
