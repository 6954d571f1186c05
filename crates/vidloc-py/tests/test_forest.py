"""`vidloc.Forest.localize` gives `vidloc predict --forest`'s poses frame by frame (same draws for
the same frame number), and None with the reason where RANSAC gives up."""

import numpy as np
import pytest

import vidloc
from conftest import records, run_cli


@pytest.fixture(scope="module")
def forest_model(work, room):
    model = work / "room.forest"
    run_cli("forest", "train", "--data", room, "--out", model, "--trees", "2", "--depth", "10",
            "--frames-per-tree", "60", "--pixels-per-frame", "300", "--refill-pixels-per-frame", "300")
    return model


def test_localize_equals_vidloc_predict_forest(work, forest_model, test_sequence):
    out_dir = work / "predict-forest"
    run_cli("predict", "--forest", forest_model, "--input", test_sequence, "--out", out_dir)
    recs = records(out_dir)
    forest = vidloc.Forest.load(forest_model)
    assert forest.image_size == (40, 30)
    seq = vidloc.Dataset.open(test_sequence).sequences[0]
    for f, rec in zip(seq.frames, recs):
        e = forest.localize(f.rgb(), f.depth(), frame=f.index, timestamp=f.timestamp)
        if rec["pose"] is None:
            assert e is None
            assert forest.reason == rec["uncertainty"]["reason"]
        else:
            assert e is not None and forest.reason is None
            assert e.translation.tolist() == rec["pose"]["t"]
            w, x, y, z = e.quaternion_wxyz.tolist()
            assert [x, y, z, w] == rec["pose"]["q_xyzw"]
            assert e.uncertainty == rec["uncertainty"]
            assert e.timestamp == rec["timestamp"]


def test_no_depth_gives_none_with_a_reason(forest_model):
    forest = vidloc.Forest.load(forest_model)
    e = forest.localize(np.zeros((30, 40, 3), np.uint8), np.zeros((30, 40), np.uint16))
    assert e is None
    assert "usable pixels" in forest.reason


def test_a_frame_of_another_size_is_refused(forest_model):
    forest = vidloc.Forest.load(forest_model)
    with pytest.raises(ValueError, match="depth: "):
        forest.localize(np.zeros((60, 80, 3), np.uint8), np.zeros((60, 80), np.uint16))
