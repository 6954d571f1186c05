"""Type stubs of the vidloc package (the classes are implemented in Rust, ``vidloc._native``)."""

import os
from pathlib import Path
from typing import Any, Callable, Mapping, Optional, Sequence as _Seq, Union

import numpy as np
import numpy.typing as npt

from . import metrics as metrics

PathLike = Union[str, os.PathLike[str]]

class VidlocError(Exception):
    """An error of vidloc's Rust side; the message is its chain of causes, outermost first."""

class Estimate:
    """The pose estimate of one frame."""
    @property
    def frame(self) -> int:
        """Index of the frame in its stream (0-based, push order)."""
    @property
    def timestamp(self) -> float:
        """Seconds."""
    @property
    def pose(self) -> npt.NDArray[np.float64]:
        """4×4 camera-to-world matrix (row-major, metres)."""
    @property
    def quaternion_wxyz(self) -> npt.NDArray[np.float64]:
        """Rotation as ``[w, x, y, z]``, ``w >= 0``."""
    @property
    def translation(self) -> npt.NDArray[np.float64]:
        """Camera centre in world coordinates, metres."""
    @property
    def uncertainty(self) -> dict[str, Any]:
        """``frames.jsonl``'s uncertainty object (``{"kind": "none"}``, ``"mixture"``, ``"mc_dropout"``, ``"forest"``)."""

class Relocalizer:
    """A trained run applied to a stream of frames (``vidloc predict``'s streaming mode)."""
    @staticmethod
    def load(
        run_dir: PathLike,
        lag: int = 0,
        window: Optional[int] = None,
        mc_samples: int = 0,
        seed: int = 0,
    ) -> Relocalizer: ...
    def push(
        self,
        rgb: Optional[npt.NDArray[np.uint8]],
        depth: Optional[Union[npt.NDArray[np.uint16], npt.NDArray[np.float32]]] = None,
        timestamp: Optional[float] = None,
    ) -> Optional[Estimate]:
        """Add the next frame; the estimate that became due, or ``None`` during the lag."""
    def finish(self) -> list[Estimate]:
        """End the stream: the last ``lag`` estimates."""
    @property
    def lag(self) -> int: ...
    @property
    def window(self) -> int: ...
    @property
    def frames_pushed(self) -> int: ...
    @property
    def input(self) -> str:
        """``"rgb"``, ``"rgbd"`` or ``"depth"``."""
    @property
    def model_kind(self) -> str:
        """``"posenet"``, ``"vidloc"`` or ``"vidloc-mdn"``."""
    @property
    def last_push_ms(self) -> float:
        """Milliseconds of the last push inside Rust (without the arrays' conversion)."""
    @property
    def last_timing(self) -> dict[str, float]:
        """``prepare_ms``, ``backbone_ms``, ``head_ms`` of the last push."""

class Forest:
    """A trained SCoRe Forest (``vidloc forest train``)."""
    @staticmethod
    def load(path: PathLike, pixels: Optional[int] = None) -> Forest: ...
    def localize(
        self,
        rgb: npt.NDArray[np.uint8],
        depth: Union[npt.NDArray[np.uint16], npt.NDArray[np.float32]],
        frame: int = 0,
        seed: int = 0,
        timestamp: float = 0.0,
    ) -> Optional[Estimate]:
        """The pose of one RGB-D frame, or ``None`` with the reason in ``reason``."""
    @property
    def reason(self) -> Optional[str]:
        """Why the last ``localize`` returned ``None``."""
    @property
    def image_size(self) -> Optional[tuple[int, int]]: ...

class Frame:
    """One frame of a dataset sequence; images decoded on demand."""
    @property
    def timestamp(self) -> float: ...
    @property
    def index(self) -> int: ...
    @property
    def pose(self) -> npt.NDArray[np.float64]:
        """4×4 camera-to-world ground truth."""
    @property
    def color_path(self) -> Path: ...
    @property
    def depth_path(self) -> Optional[Path]: ...
    def rgb(self) -> npt.NDArray[np.uint8]:
        """``(H, W, 3)`` colour image."""
    def depth(self) -> Optional[npt.NDArray[np.float32]]:
        """``(H, W)`` depth in metres (0: no reading), or ``None``."""

class DatasetSequence:
    """One sequence of a dataset (``vidloc._native.Sequence``)."""
    @property
    def name(self) -> str: ...
    @property
    def split(self) -> str:
        """``"train"`` or ``"test"``."""
    @property
    def frames(self) -> list[Frame]: ...
    def poses(self) -> npt.NDArray[np.float64]:
        """``(N, 4, 4)`` ground-truth camera-to-world poses."""
    def timestamps(self) -> list[float]: ...
    def __len__(self) -> int: ...

class Dataset:
    """A dataset root in any layout vidloc reads, or one sequence directory of it."""
    @staticmethod
    def open(path: PathLike) -> Dataset: ...
    @property
    def root(self) -> Path: ...
    @property
    def name(self) -> str: ...
    @property
    def layout(self) -> str: ...
    @property
    def units(self) -> str: ...
    @property
    def sequences(self) -> list[DatasetSequence]: ...
    def sequence(self, name: str) -> DatasetSequence: ...
    @property
    def intrinsics(self) -> Optional[dict[str, float]]: ...
    @property
    def color_intrinsics(self) -> Optional[dict[str, float]]: ...
    @property
    def depth_intrinsics(self) -> Optional[dict[str, float]]: ...

def train(
    config: PathLike,
    data: Optional[PathLike],
    out: PathLike,
    overrides: Mapping[str, Any] = ...,
    *,
    progress: Union[Callable[[dict[str, Any]], None], bool, None] = None,
    resume: bool = False,
    cache: Optional[PathLike] = None,
) -> list[dict[str, Any]]: ...
def evaluate(
    runs: Union[PathLike, _Seq[PathLike]],
    data: PathLike,
    out: PathLike,
    *,
    mc_samples: int = 20,
    window: Optional[int] = None,
    seed: int = 0,
    mean_pose: bool = False,
) -> str: ...
def demo(out: PathLike, quick: bool = True, *, seed: int = 0, scenes: _Seq[str] = ...) -> str: ...
