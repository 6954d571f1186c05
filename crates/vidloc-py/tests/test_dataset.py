"""`vidloc.Dataset` reads what the Rust readers read: layouts, splits, poses, lazily decoded
images; a sequence directory opens as a dataset of that sequence; other layouts (TUM RGB-D via
`vidloc dataset export`, RobotCar via `vidloc synth --scene street`, transforms.json) too."""

import json
from pathlib import Path

import numpy as np
import pytest

import vidloc
from conftest import REPO, run_cli


def pose_file(path: Path) -> np.ndarray:
    return np.loadtxt(path)


def test_seven_scenes_round_trip(room):
    ds = vidloc.Dataset.open(room)
    assert ds.layout == "7-Scenes"
    assert ds.name == "room"
    assert ds.units == "metres"
    names = [s.name for s in ds.sequences]
    assert names == ["seq-01", "seq-02", "seq-03"]
    assert [s.split for s in ds.sequences] == ["train", "train", "test"]
    seq = ds.sequences[0]
    assert len(seq) == 60 and len(seq.frames) == 60
    f = seq.frames[5]
    assert f.index == 5
    assert Path(f.color_path).name == "frame-000005.color.png"
    np.testing.assert_allclose(f.pose, pose_file(room / "seq-01" / "frame-000005.pose.txt"), atol=1e-7)
    np.testing.assert_allclose(seq.poses()[5], f.pose)
    assert seq.timestamps()[5] == f.timestamp
    rgb = f.rgb()
    assert rgb.shape == (30, 40, 3) and rgb.dtype == np.uint8
    depth = f.depth()
    assert depth.shape == (30, 40) and depth.dtype == np.float32
    assert (depth >= 0).all() and (depth > 0).any()
    k = ds.intrinsics
    assert k is not None and k["width"] in (40, 640)
    assert ds.sequence("seq-03").split == "test"
    with pytest.raises(vidloc.VidlocError, match="no sequence"):
        ds.sequence("seq-99")


def test_a_sequence_directory_opens_as_that_sequence(room):
    ds = vidloc.Dataset.open(room / "seq-02")
    assert [s.name for s in ds.sequences] == ["seq-02"]
    assert ds.layout == "7-Scenes"
    np.testing.assert_array_equal(ds.sequences[0].frames[0].rgb(),
                                  vidloc.Dataset.open(room).sequence("seq-02").frames[0].rgb())


def test_tum_export_reads_back_with_the_same_images_and_poses(work, room):
    tum = work / "room-tum"
    run_cli("dataset", "export", "--format", "tum", "--out", tum, room)
    ds = vidloc.Dataset.open(tum)
    assert ds.layout == "TUM RGB-D"
    src = vidloc.Dataset.open(room)
    assert sum(len(s) for s in ds.sequences) == sum(len(s) for s in src.sequences)
    a, b = src.sequences[0].frames[3], ds.sequences[0].frames[3]
    np.testing.assert_array_equal(a.rgb(), b.rgb())
    # Depth went through TUM's 5000 units per metre: equal to a fifth of a millimetre.
    np.testing.assert_allclose(a.depth(), b.depth(), atol=2e-4)
    np.testing.assert_allclose(a.pose, b.pose, atol=1e-6)


def test_robotcar_layout_is_read_and_demosaiced(work):
    street = work / "street"
    run_cli("synth", "--scene", "street", "--out", street, "--sequences", "2", "--frames", "8",
            "--width", "40", "--height", "30", "--quiet")
    ds = vidloc.Dataset.open(street)
    assert ds.layout == "Oxford RobotCar"
    f = ds.sequences[0].frames[0]
    assert f.rgb().shape == (30, 40, 3)
    assert f.depth() is None
    assert np.isfinite(f.pose).all()


def test_transforms_json_with_a_lens_is_undistorted_on_decode(work, room):
    capture = work / "capture"
    (capture / "walk").mkdir(parents=True)
    frames = []
    for i in range(10):
        name = f"frame-{i:06d}.color.png"
        (capture / "walk" / name).write_bytes((room / "seq-01" / name).read_bytes())
        m = pose_file(room / "seq-01" / f"frame-{i:06d}.pose.txt")
        gl = m.copy()
        gl[:, 1:3] *= -1  # OpenCV camera axes → OpenGL's
        frames.append({"file_path": f"walk/{name}", "transform_matrix": gl.tolist()})
    doc = {"camera_model": "OPENCV", "fl_x": 36.6, "fl_y": 36.6, "cx": 20.0, "cy": 15.0, "w": 40, "h": 30,
           "k1": 0.2, "k2": -0.05, "p1": 0.002, "p2": -0.001, "frames": frames}
    (capture / "transforms.json").write_text(json.dumps(doc))
    ds = vidloc.Dataset.open(capture)
    assert ds.layout == "transforms.json"
    assert ds.units == "unscaled"
    f = ds.sequences[0].frames[0]
    np.testing.assert_allclose(f.pose, pose_file(room / "seq-01" / "frame-000000.pose.txt"), atol=1e-6)
    raw = vidloc.Dataset.open(room).sequences[0].frames[0].rgb()
    undistorted = f.rgb()
    assert undistorted.shape == raw.shape
    assert not np.array_equal(undistorted, raw), "the lens is removed when decoding"


def test_the_real_seven_scenes_sample_when_present():
    fixture = REPO.parent / "shared" / "fixtures" / "7scenes-stairs-sample"
    if not fixture.is_dir():
        pytest.skip(f"{fixture} is not on this machine")
    ds = vidloc.Dataset.open(fixture)
    assert ds.layout == "7-Scenes"
    f = ds.sequences[0].frames[0]
    assert f.rgb().shape == (480, 640, 3)
    assert f.depth().shape == (480, 640)
