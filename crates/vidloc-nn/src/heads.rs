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
use burn::tensor::{Distribution, TensorData};
use rand::RngCore;
use vidloc_data::seed::{derived_rng, derived_seed};

use crate::lstm::{FusedBiLstm, FusedBiLstmConfig};

/// Numbers per pose: 3 translation + 4 quaternion (`w, x, y, z`).
pub const POSE_DIM: usize = 7;

/// Whether dropout layers drop (training, Monte-Carlo dropout) or pass through (inference).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stochastic {
    /// Dropout active: units are zeroed with probability `p` and the rest scaled by `1/(1-p)`;
    /// masks from the device's generator (`Device::seed`). Training.
    On,
    /// Dropout active as [`Stochastic::On`], masks drawn from a generator of our own seeded by
    /// this value (`vidloc_data::seed`), independent of the device's: Monte-Carlo dropout's
    /// passes. Why: burn draws a Bernoulli mask one element at a time through its generic
    /// sampler, which held 27 % of a Bayesian PoseNet evaluation (20 passes over 4800 frames of
    /// 1024 features) under `perf`; a ChaCha8 stream compared against a 32-bit threshold is a few
    /// instructions per element.
    Seeded(u64),
    /// Dropout is the identity.
    Off,
}

impl Stochastic {
    /// The mode of call `part` of several that together make one pass (e.g. the batches of a
    /// sequence): a [`Stochastic::Seeded`] pass gives each call its own mask stream.
    pub fn part(self, part: u64) -> Stochastic {
        match self {
            Stochastic::Seeded(seed) => Stochastic::Seeded(derived_seed(seed, &[part])),
            mode => mode,
        }
    }
}

/// Inverted dropout with probability `p` unless `mode` is [`Stochastic::Off`]. Shape-preserving.
pub fn dropout<const D: usize>(x: Tensor<D>, p: f64, mode: Stochastic) -> Tensor<D> {
    if p <= 0.0 {
        return x;
    }
    let keep = 1.0 - p;
    match mode {
        Stochastic::Off => x,
        Stochastic::On => {
            let mask = x.random_like(Distribution::Bernoulli(keep));
            (x * mask).div_scalar(keep)
        }
        Stochastic::Seeded(seed) => {
            let dims = x.dims();
            let mask = seeded_mask(dims.iter().product(), keep, seed);
            let mask = Tensor::<D>::from_data(TensorData::new(mask, dims), &x.device());
            x * mask
        }
    }
}

/// `count` inverted-dropout factors: `1/keep` with probability `keep`, else 0.
fn seeded_mask(count: usize, keep: f64, seed: u64) -> Vec<f32> {
    let mut rng = derived_rng(seed, &[]);
    // A unit is kept when a uniform 32-bit draw falls below keep · 2³².
    let threshold = (keep * 4_294_967_296.0).round() as u64;
    let scale = (1.0 / keep) as f32;
    (0..count)
        .map(|_| {
            if u64::from(rng.next_u32()) < threshold {
                scale
            } else {
                0.0
            }
        })
        .collect()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded masks keep about `keep` of the units, scaled by `1/keep`; a seed always gives the
    /// same mask, other seeds and other parts of a pass other masks.
    #[test]
    fn seeded_dropout_masks_are_reproducible_and_keep_the_right_share() {
        let keep = 0.8;
        let mask = seeded_mask(100_000, keep, 7);
        assert!(
            mask.iter().all(|&m| m == 0.0 || m == 1.25),
            "factors are 0 or 1/keep"
        );
        let kept = mask.iter().filter(|&&m| m > 0.0).count() as f64 / mask.len() as f64;
        assert!((kept - keep).abs() < 0.005, "kept {kept}");
        assert_eq!(mask, seeded_mask(100_000, keep, 7));
        assert_ne!(mask, seeded_mask(100_000, keep, 8));
        let (a, b) = (Stochastic::Seeded(7).part(0), Stochastic::Seeded(7).part(1));
        assert_ne!(a, b);
        assert_eq!(Stochastic::On.part(3), Stochastic::On);

        let device = Device::flex();
        let x = Tensor::<2>::ones([4, 50], &device);
        let dropped = dropout(x.clone(), 0.2, Stochastic::Seeded(7))
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        assert_eq!(dropped, seeded_mask(200, keep, 7));
        let identity = dropout(x.clone(), 0.2, Stochastic::Off);
        identity.into_data().assert_eq(&x.into_data(), true);
    }
}
