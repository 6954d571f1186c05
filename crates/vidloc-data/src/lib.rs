//! Datasets for camera relocalization from video: one description of frames, sequences and
//! splits ([`Dataset`]) read from any supported layout, and the machinery that turns frames into
//! network input.
//!
//! * Layouts, detected by [`Dataset::open`]: [`sevenscenes`] (Microsoft 7-Scenes and vidloc's
//!   synthetic scenes), [`cambridge`] (Cambridge Landmarks), [`tum`] (TUM RGB-D), [`robotcar`]
//!   (Oxford RobotCar, and vidloc's synthetic street), and for own data [`colmap`] (COLMAP text
//!   model) and [`transforms`] (`transforms.json`), whose sequences and splits [`ownsplit`] derives.
//! * [`clips`]: windows of frames inside one sequence, for training and for evaluation.
//! * [`image`]: decoding and preprocessing into `C×H×W` float tensors.
//! * [`lens`]: lens distortion of own captures, removed when frames are decoded.
//! * [`tum_export`]: any RGB-D dataset as TUM RGB-D folders (for tools that read only TUM).
//! * [`holdout`]: which training frames validate (the one validation rule of training and
//!   evaluation).
//! * [`PoseStats`]: training-split translation statistics, an explicit artefact.
//! * [`summary`]: counts, image sizes and spatial extent; deep validation for `vidloc dataset check`.
//!
//! All poses are camera-to-world ([`vidloc_geometry::CamToWorld`]). Every error names its file.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod atomic;
pub mod cambridge;
pub mod clips;
pub mod colmap;
pub mod csv_file;
mod dataset;
mod dir_splits;
mod error;
pub mod holdout;
pub mod image;
pub mod integrity;
pub mod lens;
mod names;
pub mod ownsplit;
pub mod progress;
pub mod robotcar;
mod scan;
pub mod seed;
pub mod sevenscenes;
mod stats;
pub mod summary;
/// The small text files' reading helpers (also used by `vidloc-frames`).
pub mod text;
pub mod transforms;
pub mod tum;
pub mod tum_export;
mod types;

pub use dataset::{Dataset, DatasetScan, OpenOptions, detect_layout};
pub use error::{DataError, UnknownName};
pub use stats::PoseStats;
pub use types::{Frame, Intrinsics, Layout, LengthUnit, Sequence, Split};
