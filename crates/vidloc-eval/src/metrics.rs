//! Summary metrics per scene and method, as `metrics.json`.
//!
//! Medians and means are over the frames that have an estimate; the "within 5 cm / 5°" and
//! "within 2 cm / 2°" percentages are over **all** test frames, so a frame without an estimate
//! counts as a miss (a method cannot look better by refusing hard frames).

use std::collections::BTreeMap;
use std::path::Path;

use vidloc_geometry::{ErrorSummary, pct_within};

use crate::atomic::write_string_atomic;
use crate::{EvalError, MethodResult};

/// The numbers reported for one method on one scene.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MethodMetrics {
    /// Test frames (with or without estimate).
    pub frames: usize,
    /// Test frames the method gave no estimate for.
    pub frames_without_estimate: usize,
    /// Median translation error over frames with an estimate, metres (`None` if there are none).
    pub median_translation_m: Option<f64>,
    /// Mean translation error, metres.
    pub mean_translation_m: Option<f64>,
    /// Median rotation error, degrees.
    pub median_rotation_deg: Option<f64>,
    /// Mean rotation error, degrees.
    pub mean_rotation_deg: Option<f64>,
    /// Percentage of all frames with error ≤ 5 cm and ≤ 5°.
    pub pct_5cm_5deg: f64,
    /// Percentage of all frames with error ≤ 2 cm and ≤ 2°.
    pub pct_2cm_2deg: f64,
}

impl MethodMetrics {
    /// Summarise one method's results.
    pub fn of(result: &MethodResult) -> MethodMetrics {
        let frames = result.frames().count();
        let errors = result.errors();
        let summary = ErrorSummary::from_errors(&errors);
        let opt = |v: f64| if v.is_finite() { Some(v) } else { None };
        MethodMetrics {
            frames,
            frames_without_estimate: frames - errors.len(),
            median_translation_m: opt(summary.median_translation_m),
            mean_translation_m: opt(summary.mean_translation_m),
            median_rotation_deg: opt(summary.median_rotation_deg),
            mean_rotation_deg: opt(summary.mean_rotation_deg),
            pct_5cm_5deg: pct_within(&errors, 0.05, 5.0, frames),
            pct_2cm_2deg: pct_within(&errors, 0.02, 2.0, frames),
        }
    }
}

/// Contents of `metrics.json`: scene → method → metrics (sorted, so the file diffs cleanly).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricsFile {
    /// Scene name → method name → metrics.
    pub scenes: BTreeMap<String, BTreeMap<String, MethodMetrics>>,
}

impl MetricsFile {
    /// Add (or replace) the metrics of each method on `scene`.
    pub fn add_scene(&mut self, scene: &str, methods: &[MethodResult]) {
        let entry = self.scenes.entry(scene.to_string()).or_default();
        for m in methods {
            entry.insert(m.method.clone(), MethodMetrics::of(m));
        }
    }

    /// Write as pretty JSON, atomically.
    pub fn write(&self, path: &Path) -> Result<(), EvalError> {
        let text = serde_json::to_string_pretty(self).map_err(|source| EvalError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        write_string_atomic(path, &(text + "\n"))
    }

    /// Read a `metrics.json`.
    pub fn read(path: &Path) -> Result<MetricsFile, EvalError> {
        let text = std::fs::read_to_string(path).map_err(|e| EvalError::io(path, e))?;
        serde_json::from_str(&text).map_err(|e| EvalError::Parse {
            path: path.to_path_buf(),
            line: e.line(),
            message: e.to_string(),
        })
    }
}
