//! The networks of vidloc and their training, on burn (the only crate of the workspace that
//! depends on it).
//!
//! * [`backbone`]: per-frame CNN features — a small CNN, torchvision-layout GoogLeNet (conv and
//!   pool layers, no FC) and EfficientNet-Lite0 — for RGB, RGB-D or depth input; [`weights`]
//!   loads torchvision / lukemelas state dicts into them.
//! * [`lstm`]: our fused bidirectional LSTM (one input projection for all timesteps, one matmul
//!   for all gates of both directions per step).
//! * [`heads`], [`model`], [`loss`]: PoseNet (CNN + FC), VidLoc (CNN → BiLSTM → linear, or a
//!   mixture density output) and the paper's pose loss / mixture NLL.
//! * [`config`] (the `vidloc-config` crate, re-exported), [`train`]: TOML-configured training
//!   with checkpoints, resume and metrics.
//! * [`checkpoint`]: the run-directory layout; [`pipeline`]: the frame → tensor chain shared by
//!   training and prediction (so that prediction never depends on `train`).
//! * [`inference`]: inference on sequences (windows, MC dropout, mixtures) for evaluation, and the
//!   frame-at-a-time [`inference::Relocalizer`] (streaming with a lag) of `vidloc predict`/`serve`.
//! * [`device`]: picks Flex (CPU) or a physical wgpu GPU; [`bench`]: the reference workloads.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]
pub mod backbone;
pub mod bench;
pub mod checkpoint;
pub mod device;
pub mod heads;
pub mod inference;
pub mod loss;
pub mod lstm;
pub mod model;
pub mod pipeline;
pub mod train;
pub mod weights;

/// The training configuration (the `vidloc-config` crate: burn-free, so that every crate that
/// reads a recipe sees the same types).
pub use vidloc_config as config;

/// burn's compute device, re-exported so that crates above this one (the application layer, the
/// CLI) pass devices around without depending on burn themselves.
pub use burn::prelude::Device;
