//! `vidloc.Forest`: a SCoRe Forest model (``vidloc forest train``) localizing RGB-D frames as
//! ``vidloc predict --forest`` does: the colour image resized onto the depth grid, depth
//! backprojected with the camera stored in the model, the pixel and RANSAC draws of frame
//! position ``frame`` ([`frame_seed`]`(seed, 0, frame)`).

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vidloc_forest::dataset::{frame_seed, rgbd_image};
use vidloc_forest::{Forest, LocalizeConfig};

use crate::estimate::EstimateData;
use crate::py::errors::{IntoPy, must_exist};
use crate::py::estimate::PyEstimate;
use crate::py::numpy_io;

/// A trained SCoRe Forest. ``localize`` returns an ``Estimate`` or ``None`` when RANSAC finds no
/// pose it trusts; ``reason`` then says why (``None`` after a success).
#[pyclass(module = "vidloc", name = "Forest")]
pub struct PyForest {
    forest: Forest,
    config: LocalizeConfig,
    reason: Option<String>,
}

#[pymethods]
impl PyForest {
    /// Loads a model file written by ``vidloc forest train``; ``pixels`` is the number of pixels
    /// scored per frame (default: ``vidloc predict --forest``'s).
    #[staticmethod]
    #[pyo3(signature = (path, pixels = None))]
    fn load(py: Python<'_>, path: PathBuf, pixels: Option<usize>) -> PyResult<PyForest> {
        must_exist(&path, "forest model")?;
        let forest = py.detach(|| vidloc_forest::model_io::load(&path)).py_err()?;
        let mut config = LocalizeConfig::default();
        if let Some(p) = pixels {
            config.pixels = p;
        }
        Ok(PyForest {
            forest,
            config,
            reason: None,
        })
    }

    /// The camera-to-world pose of one RGB-D frame (``rgb`` ``(H, W, 3)`` ``uint8``, ``depth``
    /// ``(H, W)`` ``uint16`` mm or ``float32`` m, of the camera the forest was trained on), or
    /// ``None`` with the reason in ``self.reason``. ``frame`` and ``seed`` fix the draws
    /// (``vidloc predict --forest --seed S``'s for the frame at position ``frame``).
    #[pyo3(signature = (rgb, depth, frame = 0, seed = 0, timestamp = 0.0))]
    fn localize(
        &mut self,
        py: Python<'_>,
        rgb: &Bound<'_, PyAny>,
        depth: &Bound<'_, PyAny>,
        frame: usize,
        seed: u64,
        timestamp: f64,
    ) -> PyResult<Option<PyEstimate>> {
        let rgb = numpy_io::rgb("rgb", rgb)?;
        let depth = numpy_io::depth("depth", depth)?;
        let image = rgbd_image(depth, rgb).py_err()?;
        self.forest
            .check_frame_size(image.width(), image.height())
            .map_err(|e| PyValueError::new_err(format!("depth: {e}")))?;
        let (forest, config) = (&self.forest, &self.config);
        let result =
            py.detach(|| forest.localize(&image, &forest.info.camera, config, frame_seed(seed, 0, frame)));
        Ok(match result {
            Ok(p) => {
                self.reason = None;
                Some(PyEstimate {
                    data: EstimateData::of_forest(frame, timestamp, &p),
                })
            }
            Err(why) => {
                self.reason = Some(why.to_string());
                None
            }
        })
    }

    /// Why the last ``localize`` returned ``None`` (``None`` when it gave a pose).
    #[getter]
    fn reason(&self) -> Option<String> {
        self.reason.clone()
    }

    /// The frame size the forest was trained on, ``(width, height)``, where recorded.
    #[getter]
    fn image_size(&self) -> Option<(u32, u32)> {
        self.forest.info.image_size
    }

    fn __repr__(&self) -> String {
        format!(
            "Forest(trees={}, image_size={:?})",
            self.forest.trees.len(),
            self.forest.info.image_size
        )
    }
}
