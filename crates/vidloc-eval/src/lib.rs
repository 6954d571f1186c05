//! Evaluation for vidloc: the outputs every method shares and the paper's experiments.
//!
//! * Writers, all atomic (temporary file + rename): TUM pose logs ([`tum`]), the per-frame error
//!   CSV ([`write_errors_csv`]), `metrics.json` ([`MetricsFile`]) and a Markdown table laid out
//!   like the paper's Table 1 ([`markdown_table`]).
//! * Baselines: the spline smoothing of Kroeger & Van Gool ([`smoothing`], on the Reinsch-form
//!   [`SmoothingSpline`] that matches scipy's `make_smoothing_spline`) and the aggregation of
//!   MC-dropout samples for Bayesian PoseNet ([`bayesian`]).
//! * Experiments: the window-length study ([`window`]), the RobotCar trajectory figures
//!   ([`trajectories`]) and the calibration of the mixture-density output ([`uncertainty`]).
//! * Figures ([`plots`]): top views (equal axis scales), error CDF/histogram, six pose coordinates against time,
//!   the density heat map, the window-length curve.
//!
//! * The protocol ([`protocol`]): which methods each trained run yields, the selection of λ,
//!   window and σ scale on held-out training frames, Table 1's order, every artefact.
//!
//! Methods hand their results over as [`MethodResult`]s: per test frame its ground truth and an
//! optional estimate. Nothing here knows how an estimate was made.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod atomic;
pub mod bayesian;
pub mod csv_file;
mod dataset;
mod error;
mod errors_csv;
pub mod euler;
mod metrics;
mod outputs;
pub mod pipeline;
pub mod plots;
pub mod protocol;
mod report;
pub mod rpe;
pub mod smoothing;
mod spline;
mod table;
mod track;
pub mod trajectories;
pub mod tum;
pub mod uncertainty;
pub mod window;

pub use atomic::{write_atomic, write_string_atomic};
pub use dataset::{method_result, scene_info, sequence_result};
pub use error::EvalError;
pub use errors_csv::{ERRORS_CSV_HEADER, write_errors_csv};
pub use metrics::{AmbiguitySplit, MethodMetrics, MetricsFile};
pub use outputs::{SceneOutputs, write_metrics_and_table, write_scene_outputs, write_summary};
pub use report::Report;
pub use spline::SmoothingSpline;
pub use table::{SceneInfo, format_cell, format_cell_in, format_extent, format_extent_in, markdown_table};
pub use track::{FrameResult, MethodResult, SequenceResult, slug};
pub use window::WindowRow;
