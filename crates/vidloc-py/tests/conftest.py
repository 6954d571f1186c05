"""Fixtures shared by the tests: the `vidloc` binary of this checkout (the reference the bindings
must agree with), a tiny synthetic room rendered by `vidloc synth`, and tiny runs trained on it
through the Python API (seconds each on two cores)."""

import json
import os
import shutil
import subprocess
from pathlib import Path

import pytest

import vidloc

REPO = Path(__file__).resolve().parents[3]


def vidloc_bin() -> Path:
    """`$VIDLOC_BIN`, else the workspace's release build (what `.ci/run` builds first)."""
    explicit = os.environ.get("VIDLOC_BIN")
    path = Path(explicit) if explicit else REPO / "target" / "release" / "vidloc"
    if not path.is_file():
        pytest.fail(
            f"the vidloc binary is needed as the reference: {path} does not exist "
            "(run `cargo build --release --workspace` or set VIDLOC_BIN)"
        )
    return path


def run_cli(*args: str) -> subprocess.CompletedProcess:
    out = subprocess.run([str(vidloc_bin()), *map(str, args)], capture_output=True, text=True)
    assert out.returncode == 0, f"vidloc {' '.join(map(str, args))}: {out.stderr}"
    return out


def records(out_dir: Path) -> list:
    """The lines of a `vidloc predict` output's frames.jsonl."""
    return [json.loads(l) for l in (out_dir / "frames.jsonl").read_text().splitlines()]


def tum_poses(out_dir: Path) -> list:
    return [l for l in (out_dir / "poses.txt").read_text().splitlines() if not l.startswith("#")]


@pytest.fixture(scope="session")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("vidloc")


@pytest.fixture(scope="session")
def room(work) -> Path:
    """Three sequences (two train, one test) of 60 frames at 40×30, seed 7 (the CLI tests' room)."""
    data = work / "room"
    run_cli("synth", "--out", data, "--seed", "7", "--sequences", "3", "--frames", "60",
            "--width", "40", "--height", "30", "--quiet")
    return data


TINY = """seed = 3
[model]
kind = "vidloc"
hidden_size = 16
dropout = 0.2
[data]
path = "unused"
resize = 30
crop = [40, 30]
[clip]
length = 8
stride = 8
[train]
batch_size = 4
epochs = 1
"""


def tiny_config(work: Path) -> Path:
    cfg = work / "tiny.toml"
    if not cfg.exists():
        cfg.write_text(TINY)
    return cfg


def train_tiny(work: Path, room: Path, name: str, **overrides) -> Path:
    run = work / name
    vidloc.train(tiny_config(work), room, run, overrides, progress=False)
    return run


@pytest.fixture(scope="session")
def rgb_run(work, room) -> Path:
    """A VidLoc run (clips of 8, hidden size 16, one epoch) on colour."""
    return train_tiny(work, room, "vidloc-rgb")


@pytest.fixture(scope="session")
def rgbd_run(work, room) -> Path:
    """The same on colour + depth."""
    return train_tiny(work, room, "vidloc-rgbd", **{"data.input": "rgbd"})


@pytest.fixture(scope="session")
def test_sequence(room) -> Path:
    seqs = [l.strip() for l in (room / "TestSplit.txt").read_text().splitlines() if l.strip()]
    # 7-Scenes split files name `sequenceN`; the directory is `seq-0N`.
    n = int(seqs[0].replace("sequence", ""))
    return room / f"seq-{n:02d}"


def copy_tree(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst
