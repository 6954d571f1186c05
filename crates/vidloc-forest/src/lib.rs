//! SCoRe Forest baseline (Shotton, Glocker, Zach, Izadi, Criminisi, Fitzgibbon: "Scene Coordinate
//! Regression Forests for Camera Relocalization in RGB-D Images", CVPR 2013).
//!
//! The VidLoc paper compares against it as the most accurate method of its Table 1 (a few
//! centimetres on 7-Scenes, from RGB-D input), whose weakness is that RANSAC sometimes finds no
//! pose. This crate reproduces it:
//!
//! * [`forest`]: trees trained on random pixel subsets of training frames, with the
//!   depth-adaptive depth and RGB split features of [`feature`], splits chosen by the reduction
//!   in spatial variance of the pixels' scene coordinates ([`train`]), leaves holding mean-shift
//!   modes ([`meanshift`]) of all training pixels that reach them ([`refill`]);
//! * [`ransac`]: preemptive RANSAC over the leaf modes, with hypotheses from three
//!   correspondences solved by [`kabsch`], and an explicit "no estimate" outcome, optionally
//!   with the frame's best distinct runners-up;
//! * [`temporal`]: one hypothesis per frame of a sequence chosen by a hidden Markov model with a
//!   motion prior (Viterbi offline, fixed lag streaming), short gaps bridged;
//! * [`model_io`]: the compact versioned model file;
//! * [`dataset`]: training and localizing on any RGB-D [`vidloc_data::Dataset`].
//!
//! It has no dependency on the neural-network stack.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod dataset;
pub mod error;
pub mod feature;
pub mod forest;
pub mod image;
pub mod kabsch;
pub mod meanshift;
pub mod model_io;
pub mod ransac;
pub mod refill;
mod seed;
pub mod temporal;
pub mod train;
pub mod tree;

pub use error::ForestError;
pub use feature::{FeatureKind, FeatureSet, SplitFeature};
pub use forest::{Forest, ForestConfig, FrameSource, LocalizeConfig, TrainingFrame, TrainingInfo};
pub use image::{DepthCamera, RgbdImage};
pub use kabsch::kabsch;
pub use meanshift::{MeanShiftConfig, Mode};
pub use ransac::{
    HypothesesConfig, NoPose, Observations, RansacConfig, RansacHypotheses, RansacPose, preemptive_ransac,
    preemptive_ransac_hypotheses, refine_pose,
};
pub use temporal::{MotionPrior, TemporalConfig, TemporalEstimate, TemporalSource};
pub use train::TreeConfig;
pub use tree::{Node, Tree};
