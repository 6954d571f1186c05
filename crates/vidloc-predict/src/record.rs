//! The per-frame record of `vidloc predict` (one JSON object per line of `frames.jsonl`, and
//! what `--format jsonl` prints): the pose, the model's uncertainty about it, and — when the
//! source has ground truth — the error.

use serde::Serialize;
use vidloc_eval::bayesian::aggregate_samples;
use vidloc_eval::tum::tum_line;
use vidloc_geometry::{CamToWorld, frame_error};
use vidloc_nn::inference::Uncertainty;

use crate::run::Outcome;

/// One frame's record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrameRecord {
    /// Index of the frame in the source, from 0.
    pub frame: usize,
    /// Seconds.
    pub timestamp: f64,
    /// Where the frame came from (file, `stdin frame N`).
    pub source: String,
    /// The estimate; `None` ("no estimate") when the method gave none.
    pub pose: Option<PoseRecord>,
    /// The estimate at full precision (for the pose log and scores; not serialised).
    #[serde(skip)]
    pub estimate: Option<CamToWorld>,
    pub uncertainty: UncertaintyRecord,
    /// Wall time of the step that produced the estimate (decode excluded), milliseconds. With
    /// a lag this is the step of a later frame; offline estimates share the final step's time.
    pub compute_ms: f64,
    /// Error against the ground truth, where the source has it.
    pub error: Option<ErrorRecord>,
}

/// A camera-to-world pose: position in metres, unit quaternion `x y z w` (TUM order, `w ≥ 0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseRecord {
    pub t: [f64; 3],
    pub q_xyzw: [f64; 4],
}

impl From<&CamToWorld> for PoseRecord {
    fn from(p: &CamToWorld) -> PoseRecord {
        PoseRecord {
            t: p.position(),
            q_xyzw: p.orientation().canonical().to_xyzw(),
        }
    }
}

/// The uncertainty a model reports for one frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum UncertaintyRecord {
    /// The model reports none (PoseNet, VidLoc without MC dropout).
    None,
    /// The mixture-density head's components, in the network's order.
    Mixture { components: Vec<ComponentRecord> },
    /// Monte-Carlo dropout: the spread of the samples about their mean.
    McDropout {
        samples: usize,
        /// Standard deviation of the sampled positions per axis, metres.
        translation_std_m: [f64; 3],
        /// Root-mean-square angle of the sampled orientations about their mean, degrees.
        rotation_std_deg: Option<f64>,
    },
    /// SCoRe Forest: the RANSAC inliers of the pose among the pixels scored.
    Forest { inliers: usize, observations: usize },
    /// SCoRe Forest + temporal: the frame's accepted hypotheses, and the chosen one's index and
    /// inliers, or `bridged` (interpolated across a short gap: no index, no inliers).
    ForestTemporal {
        source: String,
        hypotheses: usize,
        hypothesis: Option<usize>,
        inliers: Option<usize>,
        observations: Option<usize>,
    },
    /// No estimate for the frame (the pose is `null`), and why: SCoRe Forest's RANSAC found no
    /// pose it trusts.
    NoEstimate { reason: String },
}

/// One mixture component.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentRecord {
    pub weight: f64,
    pub mean: PoseRecord,
    /// Position σ per axis, metres.
    pub sigma_t_m: [f64; 3],
    /// σ of the quaternion components `w x y z` (unitless).
    pub sigma_q_wxyz: [f64; 4],
}

/// Error of an estimate against the ground truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorRecord {
    pub translation_m: f64,
    pub rotation_deg: f64,
}

impl UncertaintyRecord {
    /// The record of a relocalizer's uncertainty (MC-dropout samples are aggregated by
    /// [`aggregate_samples`], as `vidloc eval` does for Bayesian PoseNet).
    pub fn of(u: &Uncertainty) -> UncertaintyRecord {
        match u {
            Uncertainty::None => UncertaintyRecord::None,
            Uncertainty::Mixture(m) => UncertaintyRecord::Mixture {
                components: m
                    .components
                    .iter()
                    .map(|c| ComponentRecord {
                        weight: c.weight,
                        mean: PoseRecord::from(&c.mean),
                        sigma_t_m: c.sigma_translation_m,
                        sigma_q_wxyz: c.sigma_quaternion,
                    })
                    .collect(),
            },
            Uncertainty::Samples(s) => match aggregate_samples(s) {
                None => UncertaintyRecord::None,
                Some(a) => UncertaintyRecord::McDropout {
                    samples: a.samples,
                    translation_std_m: a.translation_var.map(f64::sqrt),
                    rotation_std_deg: a.rotation_std_deg,
                },
            },
        }
    }
}

impl FrameRecord {
    /// The record of the outcome for the frame named `source`, with its ground truth if known
    /// (no error without an estimate: scores count such a frame as a failure).
    pub(crate) fn of(
        outcome: &Outcome,
        source: String,
        truth: Option<&CamToWorld>,
        compute_ms: f64,
    ) -> FrameRecord {
        FrameRecord {
            frame: outcome.frame,
            timestamp: outcome.timestamp,
            source,
            pose: outcome.estimate.as_ref().map(PoseRecord::from),
            estimate: outcome.estimate,
            uncertainty: outcome.uncertainty.clone(),
            compute_ms,
            error: outcome.estimate.as_ref().zip(truth).map(|(p, t)| {
                let e = frame_error(p, t);
                ErrorRecord {
                    translation_m: e.translation_m,
                    rotation_deg: e.rotation_deg,
                }
            }),
        }
    }

    /// One line of JSON (no newline).
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).expect("records serialise")
    }

    /// The TUM pose-log line of the estimate (`timestamp tx ty tz qx qy qz qw`, as
    /// [`vidloc_eval::tum::write_tum`] writes), `None` without one.
    pub fn tum_line(&self) -> Option<String> {
        self.estimate.map(|p| tum_line(self.timestamp, &p))
    }
}
