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
//! function here ([`eval::evaluate`], [`experiment::window_length`], [`forest::evaluate_forest`], [`train::train_run`], [`fit::fit`],
//! [`demo::run_demo`]), so that
//! the binary only parses arguments.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod demo;
mod error;
pub mod eval;
pub mod experiment;
pub mod fit;
pub mod forest;
mod run;
pub mod train;

pub use error::AppError;
pub use run::LoadedRun;
