//! Regression heads that turn backbone features into camera poses.
//!
//! Every head outputs 7 numbers per pose: translation `x` (3, in the normalised units of
//! [`crate::model::PoseNormalizer`]) followed by a **unit** quaternion `q` in `w, x, y, z` order
//! (normalised here, at the output, so losses and predictions always see a rotation). Training
//! targets are canonical (`w ≥ 0`).
//!
//! * [`PoseNetHead`] — dropout + one fully connected layer, one pose per frame (PoseNet).
//! * [`VidLocHead`] — fused BiLSTM over the frame features of a clip, dropout, then a linear
//!   layer per time step (VidLoc).
//! * [`MixtureHead`] — the same BiLSTM, then a mixture density output per time step: `M`
//!   mixing logits, `M` 7-D means and `M` 7-D diagonal log-σ.
//!
//! Dropout is explicit ([`Stochastic`]) rather than tied to autodiff, so Monte-Carlo dropout
//! (Bayesian PoseNet) can keep it on at test time on a plain inference device.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::Distribution;

use crate::lstm::{FusedBiLstm, FusedBiLstmConfig};

/// Numbers per pose: 3 translation + 4 quaternion (`w, x, y, z`).
pub const POSE_DIM: usize = 7;

/// Whether dropout layers drop (training, Monte-Carlo dropout) or pass through (inference).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stochastic {
    /// Dropout active: units are zeroed with probability `p` and the rest scaled by `1/(1-p)`.
    On,
    /// Dropout is the identity.
    Off,
}

/// Inverted dropout with probability `p` when `mode` is [`Stochastic::On`]. Shape-preserving.
/// Random numbers come from the device's generator (`Device::seed`).
pub fn dropout<const D: usize>(x: Tensor<D>, p: f64, mode: Stochastic) -> Tensor<D> {
    if mode == Stochastic::Off || p <= 0.0 {
        return x;
    }
    let keep = 1.0 - p;
    let mask = x.random_like(Distribution::Bernoulli(keep));
    (x * mask).div_scalar(keep)
}

/// Normalises the quaternion part of poses.
///
/// - `raw`: `[..., 7]` (translation 3, quaternion 4 in any scale)
/// - returns `[..., 7]` with the last four entries divided by their Euclidean norm.
pub fn normalize_quaternion<const D: usize>(raw: Tensor<D>) -> Tensor<D> {
    let last = D - 1;
    let translation = raw.clone().narrow(last, 0, 3);
    let quaternion = raw.narrow(last, 3, 4);
    let norm = quaternion.clone().square().sum_dim(last).add_scalar(1e-12).sqrt();
    Tensor::cat(vec![translation, quaternion / norm], last)
}

/// PoseNet's regressor: dropout, then `features → 7`.
#[derive(Module, Debug)]
pub struct PoseNetHead {
    /// `[in_features → 7]`.
    pub fc: Linear,
    /// Dropout probability applied to the features.
    pub dropout: f64,
}

impl PoseNetHead {
    /// A head for `in_features` backbone features.
    pub fn new(in_features: usize, dropout: f64, device: &Device) -> PoseNetHead {
        PoseNetHead {
            fc: LinearConfig::new(in_features, POSE_DIM).init(device),
            dropout,
        }
    }

    /// - `features`: `[batch, in_features]`
    /// - returns `[batch, 7]`, unit quaternion.
    pub fn forward(&self, features: Tensor<2>, mode: Stochastic) -> Tensor<2> {
        normalize_quaternion(self.fc.forward(dropout(features, self.dropout, mode)))
    }
}

/// VidLoc's sequence regressor: BiLSTM, dropout, per-step linear layer to a pose.
#[derive(Module, Debug)]
pub struct VidLocHead {
    /// Bidirectional LSTM `[in_features → 2H]`.
    pub lstm: FusedBiLstm,
    /// `[2H → 7]`, applied at every time step.
    pub fc: Linear,
    /// Dropout probability applied to the LSTM output.
    pub dropout: f64,
}

impl VidLocHead {
    /// A head for `in_features` frame features with LSTM hidden size `hidden` per direction.
    pub fn new(in_features: usize, hidden: usize, dropout: f64, device: &Device) -> VidLocHead {
        VidLocHead {
            lstm: FusedBiLstmConfig {
                d_input: in_features,
                d_hidden: hidden,
            }
            .init(device),
            fc: LinearConfig::new(2 * hidden, POSE_DIM).init(device),
            dropout,
        }
    }

    /// - `features`: `[batch, time, in_features]`
    /// - returns `[batch, time, 7]`, unit quaternions.
    pub fn forward(&self, features: Tensor<3>, mode: Stochastic) -> Tensor<3> {
        self.readout(self.lstm.forward(features), mode)
    }

    /// What follows the BiLSTM: dropout and the per-step linear layer (streaming runs the
    /// LSTM itself, [`crate::lstm::LstmStepper`]).
    ///
    /// - `sequence`: `[batch, time, 2H]`, the BiLSTM output
    /// - returns `[batch, time, 7]`, unit quaternions.
    pub fn readout(&self, sequence: Tensor<3>, mode: Stochastic) -> Tensor<3> {
        normalize_quaternion(self.fc.forward(dropout(sequence, self.dropout, mode)))
    }
}

/// Per-time-step parameters of a diagonal Gaussian mixture over poses.
#[derive(Debug, Clone)]
pub struct MixtureParams {
    /// Unnormalised mixing weights `[batch, time, M]` (softmax gives the weights).
    pub logits: Tensor<3>,
    /// Component means `[batch, time, M, 7]`, quaternion part of unit length.
    pub means: Tensor<4>,
    /// Component log standard deviations `[batch, time, M, 7]`.
    pub log_sigma: Tensor<4>,
}

/// log-σ is clamped to this range so that a collapsing component cannot make the likelihood
/// infinite (σ from about 0.7 mm-equivalent to e⁵ in normalised units).
pub const LOG_SIGMA_RANGE: (f64, f64) = (-7.0, 5.0);

/// VidLoc with a mixture density output: BiLSTM, dropout, per-step linear layer to `M·15`
/// mixture parameters (`M` logits, `M×7` means, `M×7` log-σ).
#[derive(Module, Debug)]
pub struct MixtureHead {
    /// Bidirectional LSTM `[in_features → 2H]`.
    pub lstm: FusedBiLstm,
    /// `[2H → M·(1 + 7 + 7)]`, applied at every time step.
    pub fc: Linear,
    /// Number of mixture components `M`.
    pub components: usize,
    /// Dropout probability applied to the LSTM output.
    pub dropout: f64,
}

impl MixtureHead {
    /// A head with `components` mixture components.
    pub fn new(
        in_features: usize,
        hidden: usize,
        components: usize,
        dropout: f64,
        device: &Device,
    ) -> MixtureHead {
        MixtureHead {
            lstm: FusedBiLstmConfig {
                d_input: in_features,
                d_hidden: hidden,
            }
            .init(device),
            fc: LinearConfig::new(2 * hidden, components * (1 + 2 * POSE_DIM)).init(device),
            components,
            dropout,
        }
    }

    /// - `features`: `[batch, time, in_features]`
    /// - returns the mixture per time step (shapes in [`MixtureParams`]).
    pub fn forward(&self, features: Tensor<3>, mode: Stochastic) -> MixtureParams {
        self.readout(self.lstm.forward(features), mode)
    }

    /// What follows the BiLSTM: dropout and the per-step mixture layer.
    ///
    /// - `sequence`: `[batch, time, 2H]`, the BiLSTM output
    /// - returns the mixture per time step (shapes in [`MixtureParams`]).
    pub fn readout(&self, sequence: Tensor<3>, mode: Stochastic) -> MixtureParams {
        let [batch, time, _] = sequence.dims();
        let m = self.components;
        let sequence = dropout(sequence, self.dropout, mode);
        let raw = self.fc.forward(sequence); // [B, T, M·15]
        let logits = raw.clone().narrow(2, 0, m);
        let means = raw
            .clone()
            .narrow(2, m, m * POSE_DIM)
            .reshape([batch, time, m, POSE_DIM]);
        let log_sigma = raw
            .narrow(2, m + m * POSE_DIM, m * POSE_DIM)
            .reshape([batch, time, m, POSE_DIM]);
        MixtureParams {
            logits,
            means: normalize_quaternion(means),
            log_sigma: log_sigma.clamp(LOG_SIGMA_RANGE.0, LOG_SIGMA_RANGE.1),
        }
    }
}

impl MixtureParams {
    /// The most likely single pose per step: the mean of the component with the largest weight.
    /// Returns `[batch, time, 7]`.
    pub fn dominant_mean(&self) -> Tensor<3> {
        let [batch, time, m, _] = self.means.dims();
        let best = self.logits.clone().argmax(2); // [B, T, 1]
        let index = best.reshape([batch, time, 1, 1]).repeat_dim(3, POSE_DIM);
        debug_assert!(m > 0);
        self.means
            .clone()
            .gather(2, index)
            .reshape([batch, time, POSE_DIM])
    }
}
