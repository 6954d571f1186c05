//! Training PoseNet and VidLoc from a [`TrainConfig`](crate::config::TrainConfig) into a run
//! directory (layout in [`checkpoint`]): `vidloc train` is a thin wrapper around [`train`].

pub mod checkpoint;
pub mod features;
pub mod metrics;
pub mod pipeline;
mod run;
pub mod samples;

pub use run::{TrainError, TrainOptions, TrainOutcome, train};
