//! The application layer of vidloc, between the method crates and the binary:
//!
//! ```text
//! geometry ← data ← {synth, nn, forest, eval} ← app ← cli
//! ```
//!
//! `vidloc-eval` owns the evaluation protocol and sees trained runs only through its
//! [`TrainedRun`](vidloc_eval::protocol::TrainedRun) trait; `vidloc-nn` owns the networks and
//! knows nothing of the protocol. This crate is the one place that sees both: [`LoadedRun`]
//! implements the trait for a trained network, and each end-to-end command of the CLI is one
//! function here ([`eval::evaluate`], [`experiment::window_length`], [`forest::evaluate_forest`],
//! [`train::train_request`], [`fit::fit`], [`demo::run_demo`], [`predict::run_predict`],
//! [`serve::serve`], [`synth::render`], the dataset commands in [`dataset`]), so that the binary
//! only parses arguments: it depends on this crate alone, and each module re-exports the types
//! its command's arguments are made of.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod bench;
pub mod dataset;
pub mod demo;
pub mod device;
mod error;
pub mod eval;
pub mod experiment;
pub mod fit;
pub mod forest;
pub mod predict;
mod run;
pub mod serve;
pub mod synth;
pub mod train;

/// The one progress policy (bars, `--quiet`, `--verbose`), shared with every library crate.
pub use vidloc_data::progress;

pub use error::AppError;
pub use run::LoadedRun;
