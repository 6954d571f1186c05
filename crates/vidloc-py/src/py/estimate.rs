//! `vidloc.Estimate`: the pose of one frame, as the relocalizer or the forest gave it.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::estimate::EstimateData;
use crate::py::numpy_io::matrix_array;

/// The pose estimate of one frame.
///
/// Attributes: ``frame`` (index in the stream, from 0), ``timestamp`` (seconds), ``pose`` (4×4
/// camera-to-world ``float64`` array), ``quaternion_wxyz`` and ``translation`` (metres) of that
/// pose, ``uncertainty`` (the dict of ``frames.jsonl``'s ``uncertainty``: ``{"kind": "none"}``,
/// ``"mixture"`` with ``components``, ``"mc_dropout"``, ``"forest"`` with ``inliers``).
#[pyclass(module = "vidloc", name = "Estimate", frozen)]
pub struct PyEstimate {
    pub data: EstimateData,
}

#[pymethods]
impl PyEstimate {
    /// Index of the frame in its stream (0-based, push order).
    #[getter]
    fn frame(&self) -> usize {
        self.data.frame
    }

    /// The frame's timestamp, seconds.
    #[getter]
    fn timestamp(&self) -> f64 {
        self.data.timestamp
    }

    /// Camera-to-world pose, a 4×4 ``float64`` array (row-major, metres).
    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_array(py, &self.data.pose.matrix)
    }

    /// The pose's rotation as a unit quaternion ``[w, x, y, z]`` with ``w >= 0``.
    #[getter]
    fn quaternion_wxyz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.data.pose.quaternion_wxyz)
    }

    /// The camera centre in world coordinates, metres.
    #[getter]
    fn translation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.data.pose.translation)
    }

    /// What the model says about the pose's certainty (the ``uncertainty`` object of
    /// ``frames.jsonl``).
    #[getter]
    fn uncertainty<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let value = py
            .import("json")?
            .call_method1("loads", (self.data.uncertainty_json.as_str(),))?;
        Ok(value.cast_into::<PyDict>()?)
    }

    fn __repr__(&self) -> String {
        let t = self.data.pose.translation;
        let q = self.data.pose.quaternion_wxyz;
        format!(
            "Estimate(frame={}, timestamp={}, translation=[{:.4}, {:.4}, {:.4}], quaternion_wxyz=[{:.4}, {:.4}, {:.4}, {:.4}])",
            self.data.frame, self.data.timestamp, t[0], t[1], t[2], q[0], q[1], q[2], q[3]
        )
    }
}
