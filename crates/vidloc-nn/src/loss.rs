//! Training objectives.
//!
//! * [`pose_loss`]: the PoseNet/VidLoc loss `Σ_t α1‖x_t − x̂_t‖ + α2‖q_t − q̂_t‖` with Euclidean
//!   norms (not squared), summed over the time steps of a clip and averaged over the batch, as in
//!   the VidLoc paper. PoseNet is the `T = 1` case.
//! * [`mixture_nll`]: negative log-likelihood of the target pose under the per-step diagonal
//!   Gaussian mixture of [`MixtureHead`](crate::heads::MixtureHead), computed with a
//!   log-sum-exp over components; summed over time, averaged over the batch.
//!
//! Both take poses as `[..., 7]` = translation (normalised units) + unit quaternion `w, x, y, z`.

use burn::prelude::*;
use burn::tensor::activation::log_softmax;

use crate::heads::MixtureParams;

/// Weights of the translation and rotation terms of [`pose_loss`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LossWeights {
    /// α1, multiplies the translation error.
    pub translation: f64,
    /// α2, multiplies the quaternion error.
    pub rotation: f64,
}

/// `sqrt(Σ_last v² + ε)`: a Euclidean norm over the last dimension whose gradient stays finite
/// at zero. `[..., n]` → `[..., 1]`.
fn norm_last<const D: usize>(v: Tensor<D>) -> Tensor<D> {
    v.square().sum_dim(D - 1).add_scalar(1e-12).sqrt()
}

/// The pose loss.
///
/// - `predicted`, `target`: `[batch, time, 7]`
/// - returns a scalar `[1]`: mean over the batch of `Σ_t α1‖x_t − x̂_t‖ + α2‖q_t − q̂_t‖`.
pub fn pose_loss(predicted: Tensor<3>, target: Tensor<3>, weights: LossWeights) -> Tensor<1> {
    let [batch, _, _] = predicted.dims();
    let diff = predicted - target;
    let translation = norm_last(diff.clone().narrow(2, 0, 3));
    let rotation = norm_last(diff.narrow(2, 3, 4));
    let per_step = translation.mul_scalar(weights.translation) + rotation.mul_scalar(weights.rotation);
    per_step.sum().div_scalar(batch as f64)
}

/// Per-step log-likelihood of `target` under the mixture: `[batch, time]`.
///
/// - `mixture`: logits `[B, T, M]`, means and log-σ `[B, T, M, 7]`
/// - `target`: `[B, T, 7]`
pub fn mixture_log_likelihood(mixture: &MixtureParams, target: Tensor<3>) -> Tensor<2> {
    let [batch, time, m, dim] = mixture.means.dims();
    let target = target.unsqueeze_dim::<4>(2); // [B, T, 1, 7]
    let z = (target - mixture.means.clone()) * mixture.log_sigma.clone().neg().exp();
    let half_log_two_pi = 0.5 * (2.0 * std::f64::consts::PI).ln();
    // Σ_d [−log σ_d − ½ log 2π − ½ z_d²] → [B, T, M, 1] → [B, T, M]
    let log_density = (mixture.log_sigma.clone().neg() - z.square().mul_scalar(0.5))
        .sum_dim(3)
        .sub_scalar(dim as f64 * half_log_two_pi)
        .reshape([batch, time, m]);
    let joint = log_softmax(mixture.logits.clone(), 2) + log_density; // [B, T, M]
    // log Σ_m exp(joint): shift by the (constant) maximum for stability.
    let shift = joint.clone().max_dim(2).detach(); // [B, T, 1]
    (joint - shift.clone())
        .exp()
        .sum_dim(2)
        .log()
        .add(shift)
        .reshape([batch, time])
}

/// Mixture negative log-likelihood: `[1]`, `−Σ_t log p(y_t)` averaged over the batch.
pub fn mixture_nll(mixture: &MixtureParams, target: Tensor<3>) -> Tensor<1> {
    let [batch, _, _] = target.dims();
    mixture_log_likelihood(mixture, target)
        .sum()
        .neg()
        .div_scalar(batch as f64)
}
