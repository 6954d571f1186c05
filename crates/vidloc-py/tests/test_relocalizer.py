"""`vidloc.Relocalizer` streams the frames of a sequence to the poses `vidloc predict` writes for
the same run and frames, bit for bit (frames.jsonl carries the shortest round-trip decimal of
every float, so `==` on the parsed numbers is `==` on the f64s)."""

import numpy as np
import pytest

import vidloc
from conftest import records, run_cli, tum_poses


def stream(run, seq_dir, lag, depth_as="float32"):
    reloc = vidloc.Relocalizer.load(run, lag=lag)
    seq = vidloc.Dataset.open(seq_dir).sequences[0]
    uses_depth = "d" in reloc.input
    out = []
    for i, f in enumerate(seq.frames):
        depth = f.depth() if uses_depth else None
        if depth is not None and depth_as == "uint16":
            # The PNG's millimetres back from metres (exact: v/1000 rounds back to v).
            depth = np.round(depth.astype(np.float64) * 1000.0).astype(np.uint16)
        e = reloc.push(f.rgb(), depth, f.timestamp)
        if i < lag:
            assert e is None, f"frame {i}: nothing is due during the lag"
        else:
            assert e is not None and e.frame == i - lag
        if e is not None:
            out.append(e)
    rest = reloc.finish()
    assert len(rest) == lag
    return out + rest


def assert_same_as_cli(estimates, out_dir):
    recs = records(out_dir)
    assert len(estimates) == len(recs)
    for e, r in zip(estimates, recs):
        assert e.frame == r["frame"]
        assert e.timestamp == r["timestamp"]
        assert e.translation.tolist() == r["pose"]["t"], f"frame {e.frame}"
        w, x, y, z = e.quaternion_wxyz.tolist()
        assert [x, y, z, w] == r["pose"]["q_xyzw"], f"frame {e.frame}"
        assert e.uncertainty == r["uncertainty"]
        assert e.pose[:3, 3].tolist() == r["pose"]["t"]
        assert e.pose[3].tolist() == [0.0, 0.0, 0.0, 1.0]
    lines = ["%.6f %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % (
        e.timestamp, *e.translation, *e.quaternion_wxyz[1:], e.quaternion_wxyz[0]) for e in estimates]
    assert lines == tum_poses(out_dir)


@pytest.mark.parametrize("lag", [0, 3])
def test_streamed_colour_poses_equal_vidloc_predict(work, rgb_run, test_sequence, lag):
    out_dir = work / f"predict-rgb-lag{lag}"
    run_cli("predict", "--run", rgb_run, "--input", test_sequence, "--lag", lag, "--out", out_dir)
    assert_same_as_cli(stream(rgb_run, test_sequence, lag), out_dir)


@pytest.mark.parametrize("depth_as", ["float32", "uint16"])
def test_streamed_rgbd_poses_equal_vidloc_predict(work, rgbd_run, test_sequence, depth_as):
    out_dir = work / "predict-rgbd"
    if not out_dir.exists():
        run_cli("predict", "--run", rgbd_run, "--input", test_sequence, "--lag", 2, "--out", out_dir)
    assert_same_as_cli(stream(rgbd_run, test_sequence, 2, depth_as), out_dir)


def test_properties_and_timing(rgb_run, test_sequence):
    reloc = vidloc.Relocalizer.load(rgb_run, lag=1, window=5)
    assert (reloc.lag, reloc.window, reloc.input, reloc.model_kind) == (1, 5, "rgb", "vidloc")
    frame = vidloc.Dataset.open(test_sequence).sequences[0].frames[0]
    assert reloc.push(frame.rgb()) is None
    assert reloc.frames_pushed == 1
    assert reloc.last_push_ms > 0.0
    assert set(reloc.last_timing) == {"prepare_ms", "backbone_ms", "head_ms"}
    (e,) = reloc.finish()
    assert e.timestamp == 0.0, "no timestamp: frame index / 30"
    assert reloc.frames_pushed == 0, "finish starts a new stream"
    assert "Relocalizer(model=vidloc" in repr(reloc)
