"""Per-frame overhead of the Python binding: the wall time of `Relocalizer.push` (NumPy arrays in,
an Estimate out, converted to a 4×4 array) minus the time of the Rust `Relocalizer::push` inside
it (`last_push_ms`, timed around the Rust call alone). What remains is the binding's own work:
argument parsing, shape/dtype checks, copying the pixels, releasing and re-taking the GIL,
building the Estimate and the pose array.

    python bench/overhead.py --run RUN_DIR [--frames 300] [--size 640x480] [--depth]

Without --run a tiny run is trained first (needs the `vidloc` binary for `vidloc synth`: set
VIDLOC_BIN or build the workspace). Prints p50/p99/mean of both times and of their difference.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import vidloc


def tiny_run(work: Path) -> Path:
    repo = Path(__file__).resolve().parents[3]
    exe = os.environ.get("VIDLOC_BIN", str(repo / "target" / "release" / "vidloc"))
    data = work / "room"
    subprocess.run([exe, "synth", "--out", str(data), "--sequences", "3", "--frames", "60",
                    "--width", "64", "--height", "48", "--quiet"], check=True)
    cfg = work / "tiny.toml"
    cfg.write_text('[model]\nkind = "vidloc"\nhidden_size = 16\n[data]\npath = "x"\nresize = 48\n'
                   'crop = [64, 48]\n[clip]\nlength = 8\nstride = 8\n[train]\nbatch_size = 4\nepochs = 1\n')
    run = work / "run"
    vidloc.train(cfg, data, run, progress=False)
    return run


def stats(ms: np.ndarray) -> str:
    return f"p50 {np.percentile(ms, 50):.4f} ms, p99 {np.percentile(ms, 99):.4f} ms, mean {ms.mean():.4f} ms"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", type=Path)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--size", default="640x480", help="frame size WxH handed to push")
    ap.add_argument("--depth", action="store_true", help="also hand a uint16 depth array")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    with tempfile.TemporaryDirectory() as tmp:
        run = args.run or tiny_run(Path(tmp))
        reloc = vidloc.Relocalizer.load(run)
        rng = np.random.default_rng(0)
        frames = [rng.integers(0, 256, (h, w, 3), dtype=np.uint8) for _ in range(8)]
        depth = rng.integers(500, 4000, (h, w), dtype=np.uint16) if args.depth or "d" in reloc.input else None
        total, inner = [], []
        for i in range(args.warmup + args.frames):
            rgb = frames[i % len(frames)]
            t0 = time.perf_counter()
            e = reloc.push(rgb, depth, i / 30.0)
            pose = e.pose if e is not None else None
            t1 = time.perf_counter()
            if i >= args.warmup:
                total.append((t1 - t0) * 1e3)
                inner.append(reloc.last_push_ms)
            del pose
        total, inner = np.array(total), np.array(inner)
        overhead = total - inner
        print(f"run {run} ({reloc.model_kind}, input {reloc.input}), frames {w}x{h}, {args.frames} timed pushes")
        print(f"push from Python : {stats(total)}")
        print(f"Rust push inside : {stats(inner)}")
        print(f"binding overhead : {stats(overhead)}")
        target = 0.3
        verdict = "within" if np.median(overhead) <= target else "OVER"
        print(f"median overhead {np.median(overhead):.4f} ms: {verdict} the {target} ms target")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
