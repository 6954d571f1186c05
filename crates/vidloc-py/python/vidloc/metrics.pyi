from typing import Any, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

def pose_errors(
    estimates: Union[npt.NDArray[np.floating], Sequence[Any]],
    ground_truth: Union[npt.NDArray[np.floating], Sequence[Any]],
) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
