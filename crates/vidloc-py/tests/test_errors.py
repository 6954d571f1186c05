"""Errors become Python exceptions: a wrong array a ValueError naming the argument and what it
takes, a missing path a FileNotFoundError, anything else vidloc.VidlocError with the Rust chain."""

import numpy as np
import pytest

import vidloc


@pytest.fixture(scope="module")
def reloc(rgb_run):
    return vidloc.Relocalizer.load(rgb_run)


@pytest.mark.parametrize(
    "rgb, shape, dtype",
    [
        (np.zeros((30, 40), np.uint8), "(30, 40)", "uint8"),
        (np.zeros((30, 40, 4), np.uint8), "(30, 40, 4)", "uint8"),
        (np.zeros((30, 40, 3), np.float32), "(30, 40, 3)", "float32"),
    ],
)
def test_a_bad_colour_array_names_argument_shape_and_dtype(reloc, rgb, shape, dtype):
    with pytest.raises(ValueError) as e:
        reloc.push(rgb)
    message = str(e.value)
    assert message.startswith("rgb: expected a (H, W, 3) array of dtype uint8"), message
    assert f"got an array of shape {shape} and dtype {dtype}" in message


def test_a_bad_depth_array_and_a_non_array(reloc):
    rgb = np.zeros((30, 40, 3), np.uint8)
    with pytest.raises(ValueError, match=r"^depth: expected a \(H, W\) array of dtype uint16 .*dtype float64"):
        reloc.push(rgb, np.zeros((30, 40)))
    with pytest.raises(ValueError, match=r"^rgb: .*got a list, not a numpy.ndarray"):
        reloc.push([[0, 0, 0]])
    with pytest.raises(ValueError, match="same aspect ratio"):
        reloc.push(rgb, np.zeros((40, 40), np.uint16))


def test_non_contiguous_arrays_are_read_in_order(rgb_run):
    a, b = vidloc.Relocalizer.load(rgb_run), vidloc.Relocalizer.load(rgb_run)
    rng = np.random.default_rng(0)
    img = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    flipped = np.ascontiguousarray(img[:, ::-1])
    ea, eb = a.push(flipped), b.push(img[:, ::-1])
    assert ea.translation.tolist() == eb.translation.tolist()


def test_a_frame_of_another_size_is_a_vidloc_error(rgb_run):
    reloc = vidloc.Relocalizer.load(rgb_run)
    reloc.push(np.zeros((30, 40, 3), np.uint8))
    with pytest.raises(vidloc.VidlocError, match="frame 1 is 20x10 but the stream started with 40x30"):
        reloc.push(np.zeros((10, 20, 3), np.uint8))


def test_missing_paths_are_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        vidloc.Relocalizer.load(tmp_path / "nope")
    with pytest.raises(FileNotFoundError):
        vidloc.Dataset.open(tmp_path / "nope")
    with pytest.raises(FileNotFoundError):
        vidloc.Forest.load(tmp_path / "nope.forest")


def test_a_directory_that_is_no_run_is_a_vidloc_error_with_its_chain(tmp_path):
    with pytest.raises((vidloc.VidlocError, FileNotFoundError)) as e:
        vidloc.Relocalizer.load(tmp_path)
    assert str(tmp_path) in str(e.value)
    (tmp_path / "data").mkdir()
    with pytest.raises(vidloc.VidlocError) as e:
        vidloc.Dataset.open(tmp_path / "data")
    assert str(tmp_path / "data") in str(e.value)
    assert issubclass(vidloc.VidlocError, Exception)


def test_bad_overrides_and_scenes_are_refused(tmp_path):
    with pytest.raises(ValueError, match="overrides"):
        vidloc.train(tmp_path / "x.toml", None, tmp_path / "run", {"train.epochs": object()})
    with pytest.raises(ValueError, match="scenes"):
        vidloc.demo(tmp_path / "demo", scenes=["nowhere"])
