//! The engine's kernels: every hand-written operation on burn's Flex (CPU) backend and its
//! backward pass, kept apart from the models that use them (as burn keeps kernels in its backend
//! crates). Each op states its forward and backward kernels and goes through the one generic
//! wiring, [`flex_op`]; elsewhere (another device, another dtype) an op returns `None` and the
//! model runs burn's own operations, so models stay device-agnostic.
//!
//! - [`conv2d`]: im2col + one batched gemm, depthwise convolutions, eval-mode BatchNorm folding
//! - [`max_pool`], [`batch_norm`]: 2-D max-pooling, train/eval BatchNorm with a clamp
//! - [`lstm`]: the fused BiLSTM recurrence
//! - [`adam`]: the fused Adam step
//! - [`gemm`], [`skinny`], [`simd`], [`window`], [`flex_buffers`]: shared building blocks

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod adam;
pub mod batch_norm;
pub mod conv2d;
pub mod flex_buffers;
pub mod flex_op;
pub mod gemm;
pub mod lstm;
pub mod max_pool;
pub mod simd;
pub mod skinny;
pub mod window;
