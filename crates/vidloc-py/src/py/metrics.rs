//! `vidloc._native.pose_errors`, behind `vidloc.metrics.pose_errors` (which also takes lists of
//! estimates): arrays of matrices in, arrays of errors out.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::py::numpy_io::matrices;

/// Translation and rotation errors, one value per frame each.
type ErrorArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Per-frame errors of ``estimates`` against ``ground_truth``, both ``(N, 4, 4)``
/// camera-to-world arrays (an all-NaN matrix: no estimate for the frame). Returns
/// ``(translation, rotation_deg)``, two ``(N,)`` arrays: distance between camera centres and
/// ``2·acos|<q1, q2>|`` in degrees, vidloc's definitions; infinite for frames without an estimate.
#[pyfunction]
pub fn pose_errors<'py>(
    py: Python<'py>,
    estimates: &Bound<'py, PyAny>,
    ground_truth: &Bound<'py, PyAny>,
) -> PyResult<ErrorArrays<'py>> {
    let parse = |argument: &str, obj: &Bound<'py, PyAny>| -> PyResult<Vec<_>> {
        matrices(argument, obj)?
            .iter()
            .enumerate()
            .map(|(i, m)| {
                crate::pose::from_matrix(m)
                    .map_err(|e| PyValueError::new_err(format!("{argument}[{i}]: not a rigid pose: {e}")))
            })
            .collect()
    };
    let estimates = parse("estimates", estimates)?;
    let truth: Vec<_> = parse("ground_truth", ground_truth)?
        .into_iter()
        .enumerate()
        .map(|(i, t)| {
            t.ok_or_else(|| PyValueError::new_err(format!("ground_truth[{i}]: all NaN, a pose is needed")))
        })
        .collect::<PyResult<_>>()?;
    let (t, r) =
        crate::metrics::pose_errors(&estimates, &truth).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((PyArray1::from_vec(py, t), PyArray1::from_vec(py, r)))
}
