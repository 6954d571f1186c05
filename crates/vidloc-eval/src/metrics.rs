//! Summary metrics per scene and method, as `metrics.json`.
//!
//! As ACE and DSAC* report them: a frame **without an estimate counts as a failure with infinite
//! error**, so the median and the "within 5 cm / 5°" and "within 2 cm / 2°" percentages are over
//! **all** test frames (a method cannot look better by refusing hard frames). The conditional
//! median and the means over the answered frames only are kept under `answered_*` names. The
//! statistics are [`vidloc_geometry::ErrorSummary`]'s.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use vidloc_geometry::ErrorSummary;

use crate::atomic::write_string_atomic;
use crate::rpe::RpeMetrics;
use crate::{EvalError, MethodResult};

/// The numbers reported for one method on one scene.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MethodMetrics {
    /// Test frames (with or without estimate).
    pub frames: usize,
    /// Test frames the method gave no estimate for.
    pub frames_without_estimate: usize,
    /// Median translation error over all frames (no estimate = infinite error), metres; `None`
    /// when it is infinite (half the frames or more have no estimate) or there are no frames.
    pub median_translation_m: Option<f64>,
    /// Median rotation error over all frames (no estimate = infinite error), degrees; `None` as
    /// for the translation.
    pub median_rotation_deg: Option<f64>,
    /// Percentage of all frames with error ≤ 5 cm and ≤ 5°.
    pub pct_5cm_5deg: f64,
    /// Percentage of all frames with error ≤ 2 cm and ≤ 2°.
    pub pct_2cm_2deg: f64,
    /// Conditional median translation error over the answered frames only, metres.
    pub answered_median_translation_m: Option<f64>,
    /// Conditional median rotation error over the answered frames only, degrees.
    pub answered_median_rotation_deg: Option<f64>,
    /// Mean translation error over the answered frames, metres.
    pub answered_mean_translation_m: Option<f64>,
    /// Mean rotation error over the answered frames, degrees.
    pub answered_mean_rotation_deg: Option<f64>,
}

impl MethodMetrics {
    /// Summarise one method's results.
    pub fn of(result: &MethodResult) -> MethodMetrics {
        let errors: Vec<_> = result.frames().map(|f| f.error()).collect();
        MethodMetrics::from_summary(&ErrorSummary::of_frames(&errors))
    }

    /// The reported form of a summary: non-finite statistics become `None`.
    pub fn from_summary(s: &ErrorSummary) -> MethodMetrics {
        let opt = |v: f64| if v.is_finite() { Some(v) } else { None };
        MethodMetrics {
            frames: s.frames,
            frames_without_estimate: s.frames_without_estimate,
            median_translation_m: opt(s.median_translation_m),
            median_rotation_deg: opt(s.median_rotation_deg),
            pct_5cm_5deg: s.pct_5cm_5deg,
            pct_2cm_2deg: s.pct_2cm_2deg,
            answered_median_translation_m: opt(s.answered_median_translation_m),
            answered_median_rotation_deg: opt(s.answered_median_rotation_deg),
            answered_mean_translation_m: opt(s.answered_mean_translation_m),
            answered_mean_rotation_deg: opt(s.answered_mean_rotation_deg),
        }
    }
}

/// A method's metrics on the ambiguous test frames of a scene (e.g. those that show only one
/// of two identical rooms) and on the others, each over all of its frames: where a method fails
/// or refuses, and whether only where a single frame cannot tell.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AmbiguitySplit {
    /// Over the ambiguous frames.
    pub ambiguous: MethodMetrics,
    /// Over the other frames.
    pub elsewhere: MethodMetrics,
}

impl AmbiguitySplit {
    /// Split `result`'s frames by whether `(sequence, frame index)` is in `ambiguous`.
    pub fn of(result: &MethodResult, ambiguous: &BTreeSet<(String, usize)>) -> AmbiguitySplit {
        let part = |inside: bool| {
            let errors: Vec<_> = result
                .sequences
                .iter()
                .flat_map(|s| s.frames.iter().map(move |f| (s, f)))
                .filter(|(s, f)| ambiguous.contains(&(s.sequence.clone(), f.index)) == inside)
                .map(|(_, f)| f.error())
                .collect();
            MethodMetrics::from_summary(&ErrorSummary::of_frames(&errors))
        };
        AmbiguitySplit {
            ambiguous: part(true),
            elsewhere: part(false),
        }
    }
}

/// Contents of `metrics.json`: scene → method → metrics (sorted, so the file diffs cleanly).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MetricsFile {
    /// Scene name → method name → metrics.
    pub scenes: BTreeMap<String, BTreeMap<String, MethodMetrics>>,
    /// For scenes with perceptually aliased frames: scene name → method name → the metrics on
    /// those frames and on the others (absent when no scene has any).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub ambiguity: BTreeMap<String, BTreeMap<String, AmbiguitySplit>>,
    /// Scene name → method name → relative pose errors ([`crate::rpe`]).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub rpe: BTreeMap<String, BTreeMap<String, RpeMetrics>>,
}

impl MetricsFile {
    /// Add (or replace) the metrics and relative pose errors of each method on `scene`.
    pub fn add_scene(&mut self, scene: &str, methods: &[MethodResult]) {
        let entry = self.scenes.entry(scene.to_string()).or_default();
        for m in methods {
            entry.insert(m.method.clone(), MethodMetrics::of(m));
        }
        let entry = self.rpe.entry(scene.to_string()).or_default();
        for m in methods {
            entry.insert(m.method.clone(), RpeMetrics::of(m));
        }
    }

    /// Add (or replace) each method's [`AmbiguitySplit`] on `scene`, whose ambiguous test frames
    /// are `ambiguous` (sequence, frame index).
    pub fn add_ambiguity(
        &mut self,
        scene: &str,
        methods: &[MethodResult],
        ambiguous: &BTreeSet<(String, usize)>,
    ) {
        let entry = self.ambiguity.entry(scene.to_string()).or_default();
        for m in methods {
            entry.insert(m.method.clone(), AmbiguitySplit::of(m, ambiguous));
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
