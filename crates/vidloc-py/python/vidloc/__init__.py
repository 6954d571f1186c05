"""vidloc: camera relocalization from video (VidLoc, PoseNet, SCoRe Forest) on NumPy arrays.

The Python face of the vidloc Rust workspace: the same library ``vidloc predict``, ``vidloc
train``, ``vidloc eval`` and ``vidloc demo`` run, with frames in and poses out as arrays.

* :class:`Relocalizer` — a trained run applied to a stream of frames (``push`` / ``finish``);
* :class:`Forest` — a SCoRe Forest localizing RGB-D frames;
* :class:`Dataset` — every dataset layout vidloc reads, frames decoded lazily;
* :mod:`vidloc.metrics` — pose errors with vidloc's definitions;
* :func:`train`, :func:`evaluate`, :func:`demo` — the end-to-end commands.

Rust errors are raised as :class:`VidlocError` (message: the chain of causes), a wrong array as
``ValueError``, a missing file as ``FileNotFoundError``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Callable, Mapping, Optional, Sequence, Union

from . import metrics
from ._native import (
    Dataset,
    Estimate,
    Forest,
    Frame,
    Relocalizer,
    Sequence as DatasetSequence,
    VidlocError,
)
from . import _native

__all__ = [
    "Dataset",
    "DatasetSequence",
    "Estimate",
    "Forest",
    "Frame",
    "Relocalizer",
    "VidlocError",
    "demo",
    "evaluate",
    "metrics",
    "train",
]

PathLike = Union[str, "os.PathLike[str]"]


def _toml_value(value: Any) -> str:
    """A Python value as the TOML literal ``vidloc train --set KEY=VALUE`` parses."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, (str, os.PathLike)):
        # JSON's string escapes are TOML basic-string escapes.
        return json.dumps(os.fspath(value))
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise ValueError(f"overrides: cannot write {value!r} ({type(value).__name__}) as a TOML value")


def _tqdm_progress() -> Optional[Callable[[dict], None]]:
    """An epoch bar from tqdm when it is installed, else None."""
    try:
        from tqdm import tqdm  # type: ignore[import-not-found]
    except ImportError:
        return None
    bar = tqdm(unit="epoch", desc="training")

    def update(m: dict) -> None:
        bar.update(1)
        bar.set_postfix(loss=f"{m['train_loss']:.4f}")

    return update


def train(
    config: PathLike,
    data: Optional[PathLike],
    out: PathLike,
    overrides: Mapping[str, Any] = {},
    *,
    progress: Union[Callable[[dict], None], bool, None] = None,
    resume: bool = False,
    cache: Optional[PathLike] = None,
) -> list:
    """Train the network ``config`` (a TOML file as ``vidloc train --config`` takes) on the
    dataset ``data`` (overrides ``data.path``; ``None`` keeps the config's) into the run
    directory ``out``. ``overrides`` maps configuration keys to values, e.g.
    ``{"train.epochs": 3, "model.kind": "posenet"}`` (``--set``).

    ``progress`` is called with each finished epoch's metrics (a dict: ``epoch``,
    ``train_loss``, ``val_median_translation_m``, ``val_median_rotation_deg``, ``seconds``,
    ``frames_per_second``, ``steps``); by default a tqdm bar when tqdm is installed; ``False``:
    none. Ctrl-C stops the training before its next step and raises ``KeyboardInterrupt``; the
    checkpoints of finished epochs stay, and ``resume=True`` continues the run.

    Returns the metrics of every epoch.
    """
    sets = [f"{key}={_toml_value(value)}" for key, value in overrides.items()]
    if data is not None:
        sets.append(f"data.path={_toml_value(os.fspath(data))}")
    if progress is None:
        callback = _tqdm_progress()
    elif progress is False or progress is True:
        callback = _tqdm_progress() if progress else None
    else:
        callback = progress
    return _native.train(
        os.fspath(config),
        os.fspath(out),
        sets,
        progress=callback,
        resume=resume,
        cache=None if cache is None else os.fspath(cache),
    )


def evaluate(
    runs: Union[PathLike, Sequence[PathLike]],
    data: PathLike,
    out: PathLike,
    *,
    mc_samples: int = 20,
    window: Optional[int] = None,
    seed: int = 0,
    mean_pose: bool = False,
) -> str:
    """Evaluate trained runs on the test split of ``data`` as ``vidloc eval`` does, writing its
    artefacts (``metrics.json``, ``table.md``, ``report.md``, per-scene pose logs and figures)
    into ``out``. Returns the results table (Markdown)."""
    if isinstance(runs, (str, os.PathLike)):
        runs = [runs]
    return _native.evaluate(
        [os.fspath(r) for r in runs],
        os.fspath(data),
        os.fspath(out),
        mc_samples=mc_samples,
        window=window,
        seed=seed,
        mean_pose=mean_pose,
    )


def demo(
    out: PathLike,
    quick: bool = True,
    *,
    seed: int = 0,
    scenes: Sequence[str] = ("room", "aliased"),
) -> str:
    """Run ``vidloc demo`` into ``out`` (``quick``: the built-in quick plan). Returns the
    summary it prints. It reports no per-step progress and a Ctrl-C takes effect when it ends."""
    return _native.demo(os.fspath(out), quick=quick, seed=seed, scenes=list(scenes))
