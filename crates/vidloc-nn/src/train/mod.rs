//! Training PoseNet and VidLoc from a [`TrainConfig`](crate::config::TrainConfig) into a run
//! directory (layout in [`checkpoint`]): `vidloc train` is a thin wrapper around [`train`].

pub mod features;
pub mod metrics;
mod run;
pub mod samples;

pub use metrics::EpochMetrics;
pub use run::{TrainError, TrainOptions, TrainOutcome, train};
pub use vidloc_ops::adam::FusedAdam;

// The run-directory format and the frame → tensor chain are shared with prediction, which
// training depends on (validation runs a `TrainedModel`); they live at the crate root so that
// prediction never reaches into `train`. Re-exported under their old paths.
pub use crate::{checkpoint, pipeline};
