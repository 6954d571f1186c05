//! `vidloc.Relocalizer`: [`Relocalizer`] on a run loaded as `vidloc predict` loads it; frames
//! of the training camera are undistorted with the run's lens first, as `vidloc predict` and
//! `vidloc serve` undistort theirs. The GIL is released while the network runs.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vidloc_nn::device::{DeviceChoice, select_device};
use vidloc_nn::inference::{InputFrame, Relocalizer, StreamOptions, TrainedModel};

use crate::estimate::EstimateData;
use crate::py::errors::{IntoPy, must_exist};
use crate::py::estimate::PyEstimate;
use crate::py::numpy_io;

/// Frames per second assumed for frames pushed without a timestamp (``vidloc predict``'s
/// default for inputs without timestamps).
const DEFAULT_FPS: f64 = vidloc_frames::DEFAULT_FPS;

/// A trained run applied to a stream of frames, one at a time (``vidloc predict``'s streaming
/// mode: same arithmetic, same poses).
///
/// With ``lag=L`` the estimate of frame ``t`` may use frames up to ``t + L``: ``push`` returns
/// ``None`` for the first ``L`` frames, then the estimate of the frame ``L`` pushes back;
/// ``finish()`` returns the last ``L``. ``window`` is the number of frames the BiLSTM reads
/// (default: the run's ``clip.length``). PoseNet runs ignore both.
#[pyclass(module = "vidloc", name = "Relocalizer")]
pub struct PyRelocalizer {
    model: Arc<TrainedModel>,
    inner: Relocalizer,
    /// Milliseconds of the last `Relocalizer::push` itself (after the arrays were converted).
    last_push_ms: f64,
}

#[pymethods]
impl PyRelocalizer {
    /// Loads the run directory written by ``vidloc train`` (or ``vidloc.train``).
    ///
    /// ``mc_samples`` > 0 runs that many Monte-Carlo dropout passes per frame (seeded by
    /// ``seed``), as ``vidloc predict --mc-samples``.
    #[staticmethod]
    #[pyo3(signature = (run_dir, lag = 0, window = None, mc_samples = 0, seed = 0))]
    fn load(
        py: Python<'_>,
        run_dir: PathBuf,
        lag: usize,
        window: Option<usize>,
        mc_samples: usize,
        seed: u64,
    ) -> PyResult<PyRelocalizer> {
        must_exist(&run_dir, "trained run")?;
        let options = StreamOptions {
            lag,
            window,
            mc_samples,
            seed,
        };
        py.detach(|| -> PyResult<PyRelocalizer> {
            let device = select_device(DeviceChoice::Cpu).py_err()?.device;
            let model = Arc::new(TrainedModel::load(&run_dir, &device).py_err()?);
            let inner = Relocalizer::streaming(Arc::clone(&model), options).py_err()?;
            Ok(PyRelocalizer {
                model,
                inner,
                last_push_ms: 0.0,
            })
        })
    }

    /// Adds the next frame: ``rgb`` an ``(H, W, 3)`` ``uint8`` array (``None`` for a depth-only
    /// run), ``depth`` an ``(H, W)`` array of ``uint16`` millimetres or ``float32`` metres (0,
    /// 65535, NaN: no reading; needed when the run reads depth), ``timestamp`` in seconds
    /// (default: frame index / 30). Returns the estimate that became due, or ``None`` during
    /// the lag. Every frame must have the size of the first.
    #[pyo3(signature = (rgb, depth = None, timestamp = None))]
    fn push(
        &mut self,
        py: Python<'_>,
        rgb: Option<&Bound<'_, PyAny>>,
        depth: Option<&Bound<'_, PyAny>>,
        timestamp: Option<f64>,
    ) -> PyResult<Option<PyEstimate>> {
        let lens = self.model.lens().copied();
        let rgb = rgb
            .map(|a| numpy_io::rgb("rgb", a))
            .transpose()?
            .map(|img| match lens {
                Some(lens) => lens.undistort_rgb_if_fits(img),
                None => img,
            });
        let depth = depth
            .map(|a| numpy_io::depth("depth", a))
            .transpose()?
            .map(|img| match lens {
                Some(lens) => lens.undistort_depth_if_fits(img),
                None => img,
            });
        if let (Some(c), Some(d)) = (&rgb, &depth)
            && c.width as u64 * d.height as u64 != d.width as u64 * c.height as u64
        {
            return Err(PyValueError::new_err(format!(
                "depth: a {}x{} depth image for a {}x{} colour image; they must have the same aspect ratio",
                d.width, d.height, c.width, c.height
            )));
        }
        let timestamp = timestamp.unwrap_or(self.inner.frames_pushed() as f64 / DEFAULT_FPS);
        let frame = InputFrame {
            rgb,
            depth,
            timestamp,
        };
        let inner = &mut self.inner;
        let (estimate, ms) = py.detach(|| {
            let started = Instant::now();
            let estimate = inner.push(&frame);
            (estimate, started.elapsed().as_secs_f64() * 1e3)
        });
        self.last_push_ms = ms;
        Ok(estimate.py_err()?.map(|e| PyEstimate {
            data: EstimateData::of(&e),
        }))
    }

    /// Ends the stream: the estimates still due (the last ``lag`` frames), in frame order. The
    /// relocalizer then starts a new stream (whose first frame may have another size).
    fn finish(&mut self, py: Python<'_>) -> PyResult<Vec<PyEstimate>> {
        let inner = &mut self.inner;
        let estimates = py.detach(|| inner.finish()).py_err()?;
        Ok(estimates
            .iter()
            .map(|e| PyEstimate {
                data: EstimateData::of(e),
            })
            .collect())
    }

    /// Frames of delay ``L`` (0 for PoseNet).
    #[getter]
    fn lag(&self) -> usize {
        self.inner.lag()
    }

    /// Frames ``T`` the BiLSTM reads.
    #[getter]
    fn window(&self) -> usize {
        self.inner.window()
    }

    /// Frames pushed into the current stream.
    #[getter]
    fn frames_pushed(&self) -> usize {
        self.inner.frames_pushed()
    }

    /// What the run reads: ``"rgb"``, ``"rgbd"`` or ``"depth"``.
    #[getter]
    fn input(&self) -> String {
        self.model.config().data.input.to_string()
    }

    /// The model kind: ``"posenet"``, ``"vidloc"`` or ``"vidloc-mdn"``.
    #[getter]
    fn model_kind(&self) -> String {
        // The name the configuration files use (`model.kind`).
        serde_json::to_value(self.model.config().model.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    }

    /// Milliseconds of the last ``push`` inside Rust (the relocalizer's step alone, without the
    /// arrays' conversion): what ``bench/overhead.py`` subtracts from the time of ``push``.
    #[getter]
    fn last_push_ms(&self) -> f64 {
        self.last_push_ms
    }

    /// Where the last ``push``'s time went: ``prepare_ms``, ``backbone_ms``, ``head_ms``.
    #[getter]
    fn last_timing<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let t = self.inner.last_step_timing();
        let d = py_dict!(
            py,
            "prepare_ms" => t.prepare_ms,
            "backbone_ms" => t.backbone_ms,
            "head_ms" => t.head_ms,
        );
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Relocalizer(model={}, input={}, lag={}, window={}, frames_pushed={})",
            self.model_kind(),
            self.input(),
            self.lag(),
            self.window(),
            self.frames_pushed()
        )
    }
}
