//! `vidloc.Dataset`: [`Dataset::open`] in every layout it reads (7-Scenes, Cambridge, TUM RGB-D,
//! RobotCar, COLMAP, transforms.json), or one sequence directory inside such a root. Sequences
//! and frames are views into the one opened dataset; a frame's images are decoded only when
//! asked for, as `vidloc predict` decodes a dataset sequence's frames (undistorted with the
//! sequence's lens, depth in metres with the layout's units).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vidloc_data::image::{load_depth_scaled, load_rgb};
use vidloc_data::{Dataset, Frame, Intrinsics, Sequence, detect_layout};

use crate::py::errors::{IntoPy, VidlocError, must_exist};
use crate::py::numpy_io;

/// A dataset root (or one sequence directory of it), read in whichever layout it is in.
///
/// Attributes: ``root``, ``name``, ``layout`` (``"7-Scenes"``, ``"TUM RGB-D"``, …), ``units``
/// (``"metres"`` or ``"unscaled"``), ``sequences`` (training first, then test), ``intrinsics``
/// (the colour camera's ``fx fy cx cy width height`` as a dict, else the depth camera's, else
/// ``None``), ``color_intrinsics``, ``depth_intrinsics``.
#[pyclass(module = "vidloc", name = "Dataset", frozen)]
pub struct PyDataset {
    data: Arc<Dataset>,
}

/// One sequence of a dataset: ``name``, ``split`` (``"train"`` or ``"test"``), ``frames``.
#[pyclass(module = "vidloc", name = "Sequence", frozen)]
pub struct PySequence {
    data: Arc<Dataset>,
    sequence: usize,
}

/// One frame: ``timestamp`` (seconds), ``index`` (frame number in its sequence), ``pose`` (4×4
/// camera-to-world ground truth), ``color_path``, ``depth_path``; ``rgb()`` and ``depth()``
/// decode its images.
#[pyclass(module = "vidloc", name = "Frame", frozen)]
pub struct PyFrame {
    data: Arc<Dataset>,
    sequence: usize,
    frame: usize,
}

/// The dataset `path` is, or the one its parent is restricted to the sequence `path` names.
fn open(path: &Path) -> PyResult<Dataset> {
    if detect_layout(path).is_ok() {
        return Dataset::open(path).py_err();
    }
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    if let (Ok(_), Some(name)) = (detect_layout(parent), name) {
        let mut dataset = Dataset::open(parent).py_err()?;
        if dataset.sequences.iter().any(|s| s.name == name) {
            dataset.sequences.retain(|s| s.name == name);
            return Ok(dataset);
        }
    }
    // The root's own error says which files a layout needs.
    Dataset::open(path).py_err()
}

fn intrinsics_dict<'py>(py: Python<'py>, k: Option<Intrinsics>) -> PyResult<Option<Bound<'py, PyDict>>> {
    let Some(k) = k else { return Ok(None) };
    let d = py_dict!(
        py,
        "fx" => k.fx,
        "fy" => k.fy,
        "cx" => k.cx,
        "cy" => k.cy,
        "width" => k.width,
        "height" => k.height,
    );
    Ok(Some(d))
}

#[pymethods]
impl PyDataset {
    /// Opens a dataset root (layout detected from its files) or one sequence directory inside
    /// one (the dataset then holds that sequence only).
    #[staticmethod]
    fn open(py: Python<'_>, path: PathBuf) -> PyResult<PyDataset> {
        must_exist(&path, "dataset")?;
        let data = py.detach(|| open(&path))?;
        Ok(PyDataset { data: Arc::new(data) })
    }

    #[getter]
    fn root(&self) -> PathBuf {
        self.data.root.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.data.name.clone()
    }

    #[getter]
    fn layout(&self) -> String {
        self.data.layout.to_string()
    }

    #[getter]
    fn units(&self) -> String {
        self.data.units.to_string()
    }

    #[getter]
    fn sequences(&self) -> Vec<PySequence> {
        (0..self.data.sequences.len())
            .map(|sequence| PySequence {
                data: Arc::clone(&self.data),
                sequence,
            })
            .collect()
    }

    /// The sequence called ``name``.
    fn sequence(&self, name: &str) -> PyResult<PySequence> {
        match self.data.sequences.iter().position(|s| s.name == name) {
            Some(sequence) => Ok(PySequence {
                data: Arc::clone(&self.data),
                sequence,
            }),
            None => Err(VidlocError::new_err(format!(
                "{}: no sequence {name:?} (it has {})",
                self.data.root.display(),
                self.data
                    .sequences
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    #[getter]
    fn intrinsics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        intrinsics_dict(py, self.data.color_intrinsics.or(self.data.depth_intrinsics))
    }

    #[getter]
    fn color_intrinsics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        intrinsics_dict(py, self.data.color_intrinsics)
    }

    #[getter]
    fn depth_intrinsics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        intrinsics_dict(py, self.data.depth_intrinsics)
    }

    fn __repr__(&self) -> String {
        format!(
            "Dataset({:?}, layout={:?}, sequences={})",
            self.data.root.display().to_string(),
            self.data.layout.to_string(),
            self.data.sequences.len()
        )
    }
}

impl PySequence {
    fn get(&self) -> &Sequence {
        &self.data.sequences[self.sequence]
    }
}

#[pymethods]
impl PySequence {
    #[getter]
    fn name(&self) -> String {
        self.get().name.clone()
    }

    #[getter]
    fn split(&self) -> String {
        self.get().split.to_string()
    }

    #[getter]
    fn frames(&self) -> Vec<PyFrame> {
        (0..self.get().frames.len())
            .map(|frame| PyFrame {
                data: Arc::clone(&self.data),
                sequence: self.sequence,
                frame,
            })
            .collect()
    }

    /// The ground-truth poses of every frame, an ``(N, 4, 4)`` camera-to-world array.
    fn poses<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let ms: Vec<_> = self.get().frames.iter().map(|f| f.pose.0.to_matrix4()).collect();
        numpy_io::matrices_array(py, &ms)
    }

    /// The timestamps of every frame, seconds.
    fn timestamps(&self) -> Vec<f64> {
        self.get().frames.iter().map(|f| f.timestamp).collect()
    }

    fn __len__(&self) -> usize {
        self.get().frames.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Sequence({:?}, split={:?}, frames={})",
            self.get().name,
            self.split(),
            self.__len__()
        )
    }
}

impl PyFrame {
    fn get(&self) -> &Frame {
        &self.data.sequences[self.sequence].frames[self.frame]
    }
}

#[pymethods]
impl PyFrame {
    #[getter]
    fn timestamp(&self) -> f64 {
        self.get().timestamp
    }

    #[getter]
    fn index(&self) -> usize {
        self.get().index
    }

    #[getter]
    fn pose<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        numpy_io::matrix_array(py, &self.get().pose.0.to_matrix4())
    }

    #[getter]
    fn color_path(&self) -> PathBuf {
        self.get().color.clone()
    }

    #[getter]
    fn depth_path(&self) -> Option<PathBuf> {
        self.get().depth.clone()
    }

    /// The colour image, an ``(H, W, 3)`` ``uint8`` array (undistorted for a distorted camera,
    /// demosaiced for a raw RobotCar image).
    fn rgb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let path = &self.get().color;
        let lens = self.data.sequences[self.sequence].lens;
        let img = py.detach(|| {
            load_rgb(path).map(|img| match lens {
                Some(lens) => lens.undistort_rgb(&img),
                None => img,
            })
        });
        Ok(numpy_io::rgb_array(py, img.py_err()?))
    }

    /// The depth image in metres, an ``(H, W)`` ``float32`` array (0: no reading), or ``None``
    /// when the dataset has no depth.
    fn depth<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray2<f32>>>> {
        let Some(path) = &self.get().depth else {
            return Ok(None);
        };
        let lens = self.data.sequences[self.sequence].lens;
        let units = self.data.depth_units_per_metre();
        let img = py.detach(|| {
            load_depth_scaled(path, units).map(|img| match lens {
                Some(lens) => lens.undistort_depth(&img),
                None => img,
            })
        });
        Ok(Some(numpy_io::depth_array(py, img.py_err()?)))
    }

    fn __repr__(&self) -> String {
        let f = self.get();
        format!(
            "Frame({:?}, index={}, timestamp={})",
            f.color.display().to_string(),
            f.index,
            f.timestamp
        )
    }
}
