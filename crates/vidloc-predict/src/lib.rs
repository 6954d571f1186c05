//! Applying a trained run to frames it has never seen — the library behind `vidloc predict`.
//!
//! Frames come from [`vidloc_frames`] (folders, list files, dataset sequences, standard
//! input), go through [`vidloc_nn::inference::Relocalizer`] one at a time (streaming with a lag,
//! or the offline protocol of `vidloc eval`) and come out as
//!
//! ```text
//! <out>/poses.txt       TUM pose log (timestamp tx ty tz qx qy qz qw), a line per estimate
//! <out>/frames.jsonl    a FrameRecord per frame: pose, uncertainty, compute time, error
//! <out>/plots/top.png   without --score: the estimated trajectory from above
//! <out>/plots/axes.png  without --score: x, y, z, roll, pitch, yaw of the estimates over time
//! <out>/metrics.json    with --score: the metrics vidloc eval computes, for this sequence
//! <out>/score/          with --score: vidloc eval's pose logs, errors.csv and figures (the
//!                       trajectory figures with the ground truth)
//! ```
//!
//! A trained network ([`predict`]) or a SCoRe Forest ([`predict_forest`], RGB-D frames) runs
//! through the same loop; a frame without an estimate has a `null` pose in its record, no line
//! in the pose log, and counts as a failure in the score.
//!
//! Both logs grow while the stream runs (each line flushed) under a `.partial` name until the
//! source ends; the outputs of an earlier run into the same directory are removed first, so a
//! run that fails leaves only `.partial` files, never an older complete log beside them. The score goes through the same functions as `vidloc eval`
//! ([`vidloc_eval::sequence_result`], [`vidloc_eval::MethodMetrics`],
//! [`vidloc_eval::write_scene_outputs`]), so the numbers are the same for the same estimates.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod forest;
mod growing;
mod outputs;
mod record;
mod run;

use std::path::{Path, PathBuf};

pub use forest::{ForestPredictOptions, ForestStream, predict_forest};
pub use growing::GrowingFile;
pub use outputs::{AXES_PLOT, FRAMES_FILE, METRICS_FILE, POSES_FILE, SCORE_DIR, TOP_VIEW_PLOT};
pub use record::{ComponentRecord, ErrorRecord, FrameRecord, PoseRecord, UncertaintyRecord};
pub use run::{Outcome, PredictOptions, PredictSummary, method_name, percentile, predict};

/// Why a prediction run failed.
#[derive(Debug, thiserror::Error)]
pub enum PredictError {
    #[error(transparent)]
    Model(#[from] vidloc_nn::inference::InferenceError),
    #[error(transparent)]
    Data(#[from] vidloc_data::DataError),
    #[error(transparent)]
    Eval(#[from] vidloc_eval::EvalError),
    #[error(transparent)]
    Forest(#[from] vidloc_forest::ForestError),
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{0}")]
    Usage(String),
}

impl PredictError {
    pub(crate) fn io(path: &Path, error: std::io::Error) -> PredictError {
        PredictError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
}
