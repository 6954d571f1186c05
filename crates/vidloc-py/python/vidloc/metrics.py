"""Pose errors with vidloc's definitions (the Rust ``vidloc_geometry::frame_error``): the
distance between camera centres, and the rotation angle ``2·acos|<q1, q2>|`` in degrees. A frame
without an estimate has infinite errors, as vidloc's evaluation counts it."""

from __future__ import annotations

from typing import Any, Sequence, Tuple, Union

import numpy as np

from . import _native

__all__ = ["pose_errors"]


def _stack(argument: str, poses: Any) -> np.ndarray:
    """``(N, 4, 4)`` float64 from an array or a list of arrays / Estimates / None (NaN)."""
    if isinstance(poses, np.ndarray):
        return poses
    rows = []
    for p in poses:
        if p is None:
            rows.append(np.full((4, 4), np.nan))
        elif hasattr(p, "pose"):
            rows.append(np.asarray(p.pose, dtype=np.float64))
        else:
            rows.append(np.asarray(p, dtype=np.float64))
    if not rows:
        return np.zeros((0, 4, 4))
    return np.stack(rows)


def pose_errors(
    estimates: Union[np.ndarray, Sequence[Any]],
    ground_truth: Union[np.ndarray, Sequence[Any]],
) -> Tuple[np.ndarray, np.ndarray]:
    """Per-frame ``(translation, rotation_deg)`` errors, two ``(N,)`` float64 arrays.

    ``estimates``: an ``(N, 4, 4)`` camera-to-world array (an all-NaN matrix: no estimate), or a
    list of 4×4 arrays, :class:`vidloc.Estimate` objects and ``None``. ``ground_truth``: the same
    for the true poses (e.g. ``Sequence.poses()``); no NaN there.
    """
    return _native.pose_errors(_stack("estimates", estimates), _stack("ground_truth", ground_truth))

