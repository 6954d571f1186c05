#!/usr/bin/env bash
# Scale runs (issue 27): how the cost grows with the frame count. For each N, a synthetic room at
# 64x48 (10 Hz walks of 300 frames, the last third of the walks test) with about N training frames
# goes through the demo's recipe:
#
#   synth → train PoseNet (posenet-room.toml, one epoch) → train VidLoc on its frozen backbone
#   (vidloc-room.toml, one epoch, one feature view) → eval (both runs, 4 MC samples) →
#   forest train (the forest's defaults: 5 trees grown and refilled on 500 frames each, so its
#   work does not grow with the frame count; the dataset is still listed and sampled whole)
#
# and each stage's wall time and peak RSS (GNU time) and the disk held by the dataset, its caches
# (decoded frames, backbone features) and the runs are written to OUT/scale.csv, one row per
# (frames, stage). An epoch touches every training frame once, so each stage's work is linear in
# the frames it reads; the table says how the cost follows.
#
# Usage: scripts/scale-runs.sh OUT [N ...]     (default N: 10000 30000 100000)
# Needs target/release/vidloc and GNU time (/usr/bin/time). Disk: about 0.1 MB per frame.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BIN=${VIDLOC:-$ROOT/target/release/vidloc}
[ -x "$BIN" ] || { echo "error: $BIN missing: cargo build --release -p vidloc-cli" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "error: GNU time (/usr/bin/time) missing" >&2; exit 2; }
[ $# -ge 1 ] || { echo "usage: $0 OUT [N ...]" >&2; exit 2; }
OUT=$1
shift
SIZES=("$@")
[ ${#SIZES[@]} -gt 0 ] || SIZES=(10000 30000 100000)
CONFIGS=$ROOT/crates/vidloc-nn/configs
FRAMES_PER_WALK=300
mkdir -p "$OUT"
CSV=$OUT/scale.csv
[ -f "$CSV" ] || echo "train_frames,test_frames,stage,wall_s,peak_rss_mb,dataset_mb,frame_cache_mb,feature_cache_mb,runs_mb" >"$CSV"

mb() { if [ -e "$1" ]; then du -sm "$1" | cut -f1; else echo 0; fi; }
# Megabytes of the files in the cache directory whose names end in $2.
cache_mb() { find "$1" -maxdepth 1 -name "*$2" -printf '%s\n' 2>/dev/null | awk '{ s += $1 } END { printf "%d", s / 1048576 }'; }

for n in "${SIZES[@]}"; do
    # Walks: the synthesizer keeps the last third (at least one) for testing.
    walks=$(( (n * 3 + FRAMES_PER_WALK * 2 - 1) / (FRAMES_PER_WALK * 2) ))
    test_walks=$(( walks / 3 > 0 ? walks / 3 : 1 ))
    train_frames=$(( (walks - test_walks) * FRAMES_PER_WALK ))
    test_frames=$(( test_walks * FRAMES_PER_WALK ))
    D=$OUT/n$n
    data=$D/room
    cache=$D/cache
    mkdir -p "$D"
    echo "== $train_frames training frames, $test_frames test frames ($walks walks of $FRAMES_PER_WALK)"
    stage() {
        local name=$1
        shift
        echo "-- $name: $*"
        /usr/bin/time -f '%e %M' -o "$D/$name.time" "$@" >"$D/$name.log" 2>&1 \
            || { echo "error: $name failed, see $D/$name.log" >&2; exit 2; }
        read -r wall rss <"$D/$name.time"
        printf '%s,%s,%s,%s,%d,%s,%s,%s,%s\n' "$train_frames" "$test_frames" "$name" "$wall" $((rss / 1024)) \
            "$(mb "$data")" "$(cache_mb "$cache" .frames)" "$(cache_mb "$cache" .f32)" "$(mb "$D/runs")" | tee -a "$CSV"
    }
    stage synth "$BIN" -q synth --scene room --out "$data" --force --sequences "$walks" \
        --frames "$FRAMES_PER_WALK" --fps 10 --width 64 --height 48
    stage train-posenet "$BIN" -q train --config "$CONFIGS/posenet-room.toml" --data "$data" \
        --out "$D/runs/posenet" --cache "$cache" --set train.epochs=1
    stage train-vidloc "$BIN" -q train --config "$CONFIGS/vidloc-room.toml" --data "$data" \
        --out "$D/runs/vidloc" --cache "$cache" --set train.epochs=1 --set train.feature_views=1 \
        --set "model.init_backbone_from=\"$D/runs/posenet\""
    stage eval "$BIN" -q eval --run "$D/runs/posenet" --run "$D/runs/vidloc" --data "$data" \
        --out "$D/eval" --mc-samples 4
    stage forest-train "$BIN" -q forest train --data "$data" --output "$D/runs/room.forest"
done
echo "wrote $CSV"
