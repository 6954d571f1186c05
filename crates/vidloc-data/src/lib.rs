//! Datasets for camera relocalization from video: one description of frames, sequences and
//! splits ([`Dataset`]) read from any supported layout, and the machinery that turns frames into
//! network input.
//!
//! * Layouts, detected by [`Dataset::open`]: [`sevenscenes`] (Microsoft 7-Scenes and vidloc's
//!   synthetic scenes), [`cambridge`] (Cambridge Landmarks), [`tum`] (TUM RGB-D).
//! * [`frames`]: frames without ground truth (folders, lists, sequences, standard input) for
//!   applying a trained model.
//! * [`clips`]: windows of frames inside one sequence, for training and for evaluation.
//! * [`image`]: decoding and preprocessing into `C×H×W` float tensors.
//! * [`cache`]: decode a split once at the training resolution, read it back without decoding.
//! * [`PoseStats`]: training-split translation statistics, an explicit artefact.
//! * [`summary`]: counts, image sizes and spatial extent; deep validation for `vidloc dataset check`.
//!
//! All poses are camera-to-world ([`vidloc_geometry::CamToWorld`]). Every error names its file.

mod atomic;
pub mod cache;
pub mod cambridge;
pub mod clips;
mod dataset;
mod error;
pub mod frames;
pub mod image;
mod scan;
pub mod sevenscenes;
mod stats;
pub mod summary;
mod text;
pub mod tum;
mod types;

pub use dataset::{Dataset, DatasetScan, OpenOptions, detect_layout};
pub use error::DataError;
pub use stats::PoseStats;
pub use types::{Frame, Intrinsics, Layout, Sequence, Split};
