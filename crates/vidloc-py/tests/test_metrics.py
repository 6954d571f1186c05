"""`vidloc.metrics.pose_errors` gives the errors `vidloc predict --score` writes per frame (the
Rust definitions), takes estimate lists with None, and refuses what is not a pose."""

import numpy as np
import pytest

import vidloc
from conftest import records, run_cli


def test_errors_equal_the_cli_scores(work, rgb_run, test_sequence):
    out_dir = work / "predict-scored"
    run_cli("predict", "--run", rgb_run, "--input", test_sequence, "--score", "--out", out_dir)
    recs = records(out_dir)
    seq = vidloc.Dataset.open(test_sequence).sequences[0]
    reloc = vidloc.Relocalizer.load(rgb_run)
    estimates = [reloc.push(f.rgb(), None, f.timestamp) for f in seq.frames]
    t, r = vidloc.metrics.pose_errors(estimates, seq.poses())
    assert t.tolist() == [rec["error"]["translation_m"] for rec in recs]
    # The rotations went through 4×4 matrices (estimate and ground truth alike) and back to
    # quaternions: equal up to that round trip's last bits.
    np.testing.assert_allclose(r, [rec["error"]["rotation_deg"] for rec in recs], rtol=1e-12, atol=1e-9)


def test_known_errors_and_missing_estimates():
    truth = np.stack([np.eye(4)] * 3)
    est = truth.copy()
    est[0, :3, 3] = [3.0, 4.0, 0.0]
    c, s = np.cos(np.radians(10)), np.sin(np.radians(10))
    est[1, :2, :2] = [[c, -s], [s, c]]
    est[2] = np.nan
    t, r = vidloc.metrics.pose_errors(est, truth)
    assert t[0] == 5.0 and r[0] == 0.0
    assert abs(r[1] - 10.0) < 1e-9 and t[1] == 0.0
    assert np.isinf(t[2]) and np.isinf(r[2])
    t2, r2 = vidloc.metrics.pose_errors([est[0], est[1], None], list(truth))
    assert t2.tolist() == t.tolist() and r2.tolist() == r.tolist()


def test_bad_inputs():
    with pytest.raises(ValueError, match="estimates: expected an \\(N, 4, 4\\)"):
        vidloc.metrics.pose_errors(np.zeros((2, 3, 4)), np.zeros((2, 4, 4)))
    with pytest.raises(ValueError, match="2 estimates for 1 ground-truth"):
        vidloc.metrics.pose_errors(np.stack([np.eye(4)] * 2), np.eye(4)[None])
    with pytest.raises(ValueError, match=r"estimates\[0\]: not a rigid pose"):
        vidloc.metrics.pose_errors(2 * np.eye(4)[None], np.eye(4)[None])
