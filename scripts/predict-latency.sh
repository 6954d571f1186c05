#!/usr/bin/env bash
# Streaming latency of VidLoc per frame (vidloc_nn::inference::latency, through the stream_latency
# example): freshly initialised networks (the arithmetic of a trained one), seeded random frames,
# the time of Relocalizer::push from the decoded frame to the pose; warm-up pushes fill the window
# first, so every timed frame runs the BiLSTM over a full window. One JSON line per row, after
# the machine's load. Run it on a quiet machine for the README's numbers.
#   scripts/predict-latency.sh [FRAMES]        (default 500 timed frames; EfficientNet: FRAMES/5)
set -euo pipefail
FRAMES=${1:-500}
cargo build --release -q -p vidloc-nn --example stream_latency
BIN=target/release/examples/stream_latency
echo "# $(uptime)"
echo "# $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
# Small CNN at 64x48 (RGB-D, features pooled 2x2 = 1024, hidden 256), T = 100, L = 0 and 5.
SMALL=(--config crates/vidloc-nn/configs/vidloc-room.toml --set clip.length=100 --frame-size 64x48)
"$BIN" "${SMALL[@]}" --frames "$FRAMES" --lag 0
"$BIN" "${SMALL[@]}" --frames "$FRAMES" --lag 5
# EfficientNet-Lite0 at 224x224 (RGB, 1280 features, hidden 128) from 640x480 camera frames,
# T = 100 and the config's clip length (20), L = 0.
EFF=(--config crates/vidloc-nn/configs/effnet-frozen-vidloc.toml --set data.resize=224
     --set 'data.crop=[224,224]' --frame-size 640x480)
"$BIN" "${EFF[@]}" --set clip.length=100 --frames $((FRAMES / 5)) --lag 0
"$BIN" "${EFF[@]}" --frames $((FRAMES / 5)) --lag 0
echo "# $(uptime)"
