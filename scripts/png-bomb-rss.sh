#!/usr/bin/env bash
# Issue #23, decoding limits: a real 20000x20000 grey PNG (389 KB, 400 megapixels) as
# `vidloc predict --input` is refused from its header — exit 2, one error line — and the peak RSS
# and wall time are printed next to those of a normal frame of the same run. A tiny room and a
# one-epoch VidLoc run are made first (seconds).
#   scripts/png-bomb-rss.sh [WORKDIR]        (default: a temporary directory, removed after)
set -euo pipefail
cargo build --release -q -p vidloc-cli
BIN=$PWD/target/release/vidloc
WORK=${1:-$(mktemp -d)}
[ -n "${1:-}" ] || trap 'rm -rf "$WORK"' EXIT
cd "$WORK"
python3 - <<'PY'
import struct, zlib
def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
w = h = 20000
z = zlib.compressobj(9)
row = b"\0" * (w + 1)
idat = b"".join(z.compress(row) for _ in range(h)) + z.flush()
with open("bomb.png", "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0))
            + chunk(b"IDAT", idat) + chunk(b"IEND", b""))
PY
"$BIN" synth --out room --sequences 3 --frames 20 --width 40 --height 30 --quiet
cat > vidloc.toml <<TOML
seed = 3
[model]
kind = "vidloc"
hidden_size = 16
[data]
path = "room"
resize = 30
crop = [40, 30]
[clip]
length = 4
stride = 4
[train]
batch_size = 4
epochs = 1
TOML
"$BIN" train --config vidloc.toml --out run --quiet
NORMAL=$(ls room/*/*.color.png 2>/dev/null | head -1 || true)
[ -n "$NORMAL" ] || NORMAL=$(find room -name '*.png' ! -name '*depth*' | head -1)
measure() { # label input
    local status=0
    /usr/bin/time -f "%M %e" -o time.txt "$BIN" predict --run run --input "$2" --out "out-$1" 2> err.txt || status=$?
    read -r rss secs < <(tail -1 time.txt)
    echo "$1: $(stat -c %s "$2") bytes, exit $status, peak RSS $((rss / 1024)) MiB, ${secs} s; stderr: $(grep -v '^$' err.txt | tail -1)"
}
echo "# $(uptime)"
measure normal "$NORMAL"
measure bomb bomb.png
