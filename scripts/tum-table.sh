#!/usr/bin/env bash
# The README's TUM RGB-D freiburg1_rpy table in one go: chunked split, frozen EfficientNet-Lite0
# PoseNet / VidLoc (RGB) / VidLoc (RGB-D), the SCoRe Forest, the mean-pose baseline, one eval.
#   scripts/tum-table.sh /path/to/gpu_odometry/data [WORK_DIR (default: out/fr1_rpy-table)]
# Needs the release binary (cargo build --release) and .weights/ (scripts/fetch-weights.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
src=${1:?usage: scripts/tum-table.sh /path/to/gpu_odometry/data [WORK_DIR]}
work=${2:-out/fr1_rpy-table}
v=target/release/vidloc
c=crates/vidloc-nn/configs
d=$work/fr1_rpy
python3 scripts/tum-chunks.py "$src" "$d" 2.0 3
python3 scripts/tum-mean-pose.py "$d" "$work/meanpose"
for run in posenet vidloc vidloc-rgbd; do
  case $run in
    posenet) cfg=effnet-frozen-posenet.toml ;;
    vidloc) cfg=effnet-frozen-vidloc.toml ;;
    vidloc-rgbd) cfg=effnet-frozen-vidloc-rgbd.toml ;;
  esac
  rm -rf "$work/runs/$run"
  /usr/bin/time -f "$run: %e s wall" "$v" train --config "$c/$cfg" --data "$d" --out "$work/runs/$run" --quiet
done
/usr/bin/time -f "forest train: %e s wall" "$v" forest train --data "$d" --output "$work/runs/fr1.forest" --seed 1
rm -rf "$work/forest"
"$v" forest eval --model "$work/runs/fr1.forest" --data "$d" --out "$work/forest"
rm -rf "$work/table"
"$v" eval --run "$work/runs/posenet" --run "$work/runs/vidloc" --run "$work/runs/vidloc-rgbd" --data "$d" \
  --mc-samples 4 --poses "Mean pose=$work/meanpose" --poses "SCoRe Forest (RGB-D)=$work/forest/poses/score-forest" \
  --out "$work/table"
