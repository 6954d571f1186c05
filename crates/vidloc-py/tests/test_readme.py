"""The README's "From Python" example runs as written: its code block is taken from README.md and
executed in a directory holding what it names (`data/room`, `runs/vidloc`, `walk.mp4`). Without
OpenCV installed, a NumPy stand-in for the three `cv2` calls it makes plays the test sequence's
frames as the "video"; with OpenCV, the frames are written to a real MP4 and read back by it."""

import os
import re
import sys
import types
from pathlib import Path

import numpy as np

import vidloc
from conftest import REPO


def readme_example() -> str:
    readme = (REPO / "README.md").read_text()
    section = readme.split("## From Python", 1)[1]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert blocks, "README.md's From Python section has no python block"
    return blocks[0]


def frames_of(sequence: Path) -> list:
    ds = vidloc.Dataset.open(sequence.parent)
    seq = next(s for s in ds.sequences if s.name == sequence.name)
    return [f.rgb() for f in seq.frames]


def stand_in_cv2(frames: list) -> types.ModuleType:
    """`cv2.VideoCapture` over RGB frames (handed out as BGR, as OpenCV does), `cv2.cvtColor`
    for BGR → RGB and `CAP_PROP_POS_MSEC` at 30 frames/s."""
    cv2 = types.ModuleType("cv2")
    cv2.COLOR_BGR2RGB = 4
    cv2.CAP_PROP_POS_MSEC = 0

    class VideoCapture:
        def __init__(self, source):
            assert Path(source).is_file(), source
            self.at = 0

        def read(self):
            if self.at >= len(frames):
                return False, None
            self.at += 1
            return True, np.ascontiguousarray(frames[self.at - 1][:, :, ::-1])

        def get(self, prop):
            assert prop == cv2.CAP_PROP_POS_MSEC
            return (self.at - 1) * 1000.0 / 30.0

    cv2.VideoCapture = VideoCapture
    cv2.cvtColor = lambda img, code: np.ascontiguousarray(img[:, :, ::-1])
    return cv2


def test_the_readme_example_runs(room, rgb_run, test_sequence, tmp_path, monkeypatch, capsys):
    frames = frames_of(test_sequence)
    (tmp_path / "data").mkdir()
    (tmp_path / "runs").mkdir()
    os.symlink(room, tmp_path / "data" / "room")
    os.symlink(rgb_run, tmp_path / "runs" / "vidloc")
    try:
        import cv2  # noqa: F401  (a real OpenCV: write the frames as a video it reads back)

        h, w = frames[0].shape[:2]
        out = cv2.VideoWriter(str(tmp_path / "walk.mp4"), cv2.VideoWriter_fourcc(*"mp4v"), 30, (w, h))
        for f in frames:
            out.write(np.ascontiguousarray(f[:, :, ::-1]))
        out.release()
    except ImportError:
        (tmp_path / "walk.mp4").write_bytes(b"")
        monkeypatch.setitem(sys.modules, "cv2", stand_in_cv2(frames))
    monkeypatch.chdir(tmp_path)
    scope: dict = {}
    exec(compile(readme_example(), "README.md", "exec"), scope)
    printed = capsys.readouterr().out.splitlines()
    # One line for the dataset, one per estimate given during the lag-2 stream, then the rest.
    assert "train" in printed[0] and "test" in printed[0], printed[0]
    streamed = len(printed) - 1
    assert streamed == len(frames) - 2, (streamed, len(frames))
    assert len(scope["poses"]) == 2
    assert all(np.asarray(p).shape == (4, 4) for p in scope["poses"])
