//! Python bindings of vidloc: `import vidloc` (built by maturin from `pyproject.toml`).
//!
//! Python users hand frames over as NumPy arrays and get poses back without files or a server;
//! the work is the library the CLI runs, never a re-implementation:
//!
//! * `vidloc.Relocalizer` is [`vidloc_nn::inference::Relocalizer`] on a run loaded as `vidloc
//!   predict` loads it (frames of a distorted training camera undistorted with the run's lens, as
//!   `vidloc predict` and `vidloc serve` do), so a streamed sequence gives `vidloc predict`'s
//!   poses bit for bit;
//! * `vidloc.Forest` is [`vidloc_forest::Forest::localize`] with `vidloc predict --forest`'s
//!   per-frame draws; `vidloc.Dataset` is [`vidloc_data::Dataset::open`] (every layout);
//! * `vidloc.metrics.pose_errors` is [`vidloc_geometry::frame_error`];
//! * `vidloc.train`, `vidloc.evaluate`, `vidloc.demo` are vidloc-app's library calls.
//!
//! The crate has two halves. The conversions between arrays and vidloc's types ([`arrays`],
//! [`pose`], [`estimate`], [`metrics`]) are plain Rust, compiled and unit-tested in every
//! workspace build. The PyO3 glue (`py`) is compiled only with the `python` feature, which
//! maturin turns on: a workspace `cargo test` needs no Python interpreter and never links
//! libpython (an extension module must not), and PyO3 learns from maturin
//! (`PYO3_BUILD_EXTENSION_MODULE`) that it builds an extension module.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod arrays;
pub mod estimate;
pub mod metrics;
pub mod pose;
#[cfg(feature = "python")]
mod py;
