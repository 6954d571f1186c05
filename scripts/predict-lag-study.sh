#!/usr/bin/env bash
# Streaming VidLoc on the aliased synthetic scene: median error for lag L = 0, 5, 20 and for the
# offline protocol, and the per-frame compute time (p50/p99) of `vidloc predict`, small CNN at
# 64x48 with a window of T = 100. Small on purpose (12 walks of 300 frames, few epochs): the
# numbers show the effect of the lag, not the paper's accuracy.
#   scripts/predict-lag-study.sh [WORK_DIR]          (default: out/lag-study)
set -euo pipefail
VIDLOC=${VIDLOC:-target/release/vidloc}
W=${1:-out/lag-study}
mkdir -p "$W"
[ -d "$W/aliased" ] || "$VIDLOC" synth --scene aliased --out "$W/aliased" --seed 0 --sequences 12 \
    --frames 300 --fps 10 --width 64 --height 48
[ -d "$W/posenet" ] || "$VIDLOC" train --config crates/vidloc-nn/configs/posenet-room.toml --quiet \
    --set data.path="$W/aliased" --set train.epochs=4 --out "$W/posenet"
[ -d "$W/vidloc" ] || "$VIDLOC" train --config crates/vidloc-nn/configs/vidloc-room.toml --quiet \
    --set data.path="$W/aliased" --set model.init_backbone_from="$W/posenet" \
    --set clip.length=100 --set clip.stride=10 --set train.epochs=6 --out "$W/vidloc"
TEST=$(sed -n 's/^sequence\([0-9]*\)/\1/p' "$W/aliased/TestSplit.txt" | head -1)
SEQ=$(printf "%s/aliased/seq-%02d" "$W" "$TEST")
row() { # label, args...
    local label=$1; shift
    "$VIDLOC" predict --run "$W/vidloc" --input "$SEQ" --score --out "$W/predict-$label" "$@" 2> "$W/predict-$label.log"
    python3 - "$W/predict-$label" "$label" <<'PY'
import json, re, sys
d, label = sys.argv[1], sys.argv[2]
# The one method scored, under vidloc eval's column name (e.g. "VidLoc (RGB-D)").
m = next(iter(next(iter(json.load(open(f"{d}/metrics.json"))["scenes"].values())).values()))
# Per pushed frame (backbone, plus the head over the window when streaming), from the summary.
p50, p99 = re.search(r"p50 ([0-9.]+) ms, p99 ([0-9.]+) ms", open(f"{d}.log").read()).groups()
print(f"| {label} | {m['median_translation_m']:.3f} | {m['median_rotation_deg']:.2f} | {m['pct_5cm_5deg']:.1f} | {p50} | {p99} |")
PY
}
echo "| mode | median translation (m) | median rotation (°) | % ≤ 5 cm/5° | compute p50 (ms) | compute p99 (ms) |"
echo "|---|---|---|---|---|---|"
row "L=0" --lag 0 --window 100
row "L=5" --lag 5 --window 100
row "L=20" --lag 20 --window 100
row "offline" --offline --window 100
