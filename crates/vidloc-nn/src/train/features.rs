//! Frozen-backbone training of VidLoc (`model.freeze_backbone = true`): the CNN of a trained
//! run (`model.init_backbone_from`, typically PoseNet) is kept fixed and only the sequence head
//! (BiLSTM + linear, or the mixture output) is trained.
//!
//! Why: trained end to end on a CPU, VidLoc gets few optimiser steps — every step runs the CNN
//! forward and backward over every frame of every clip — and its BiLSTM, starting from scratch,
//! never learns to use the temporal context. With the backbone frozen, every training frame's
//! feature vector is computed **once** ([`FeatureCache::compute`], inference mode, so batch norm
//! uses its running statistics and none of them change) and a step costs only the head: long
//! clips (`clip.length` 50–100 with `clip.skip`) and thousands of steps become cheap.
//!
//! The network that is trained and checkpointed is still the whole VidLoc (backbone + head): the
//! loss depends on the head alone, so the backbone gets no gradient, Adam leaves it untouched and
//! the saved backbone is bit-identical to the source run's. Prediction
//! ([`crate::predict::TrainedModel`]) loads it like any VidLoc run.

use burn::prelude::*;
use rand::Rng;
use vidloc_data::cache::FrameStore;
use vidloc_data::image::View;

use crate::backbone::Backbone;
use crate::heads::{POSE_DIM, Stochastic, dropout};
use crate::loss::{LossWeights, mixture_nll, pose_loss};
use crate::model::{Network, SequenceOutput, head_forward};
use crate::pipeline;
use crate::train::samples::EpochData;

/// Frames per backbone pass when features are computed.
const FRAMES_PER_PASS: usize = 64;

/// How the frames are presented to the backbone for the cache.
#[derive(Debug, Clone, Copy)]
pub struct FeatureViews {
    /// View 0 (evaluation view: centre crop, no jitter).
    pub centre: View,
    /// Views `1..count` (training view: random crop and colour jitter as `[augment]` says).
    pub augmented: View,
    /// Per-channel colour gain amplitude of the augmented views (0: none).
    pub channel_gain: f32,
    /// Views per frame (at least 1).
    pub count: usize,
}

/// Per-frame feature vectors of a frame store, `views` versions of each frame.
#[derive(Debug, Clone)]
pub struct FeatureCache {
    /// Features per frame.
    pub dim: usize,
    /// Frames of the store.
    pub frames: usize,
    /// Versions of each frame: view 0 is the centre crop, the others augmented.
    pub views: usize,
    /// `[views, frames, dim]`, row-major.
    pub values: Vec<f32>,
}

impl FeatureCache {
    /// Runs `backbone` (inference device and mode) over every frame of `store`, once per view
    /// of `views` (augmented views draw independently per frame from `rng`).
    pub fn compute(
        backbone: &Backbone,
        store: &FrameStore,
        views: &FeatureViews,
        rng: &mut impl Rng,
        device: &Device,
    ) -> FeatureCache {
        let frames = store.len();
        let dim = backbone.out_dim();
        let channels = store.spec().mode.channels();
        let count = views.count.max(1);
        let mut values = Vec::with_capacity(count * frames * dim);
        for view_index in 0..count {
            let view = if view_index == 0 {
                &views.centre
            } else {
                &views.augmented
            };
            let (w, h) = (view.width as usize, view.height as usize);
            for start in (0..frames).step_by(FRAMES_PER_PASS) {
                let end = (start + FRAMES_PER_PASS).min(frames);
                let mut pixels = Vec::with_capacity((end - start) * channels * w * h);
                for i in start..end {
                    let mut frame = store.tensor(i, view, rng);
                    if view_index > 0 && views.channel_gain > 0.0 {
                        let a = views.channel_gain;
                        let gains = std::array::from_fn(|_| rng.random_range(1.0 - a..=1.0 + a));
                        pipeline::apply_channel_gains(&mut frame, channels, w * h, gains);
                    }
                    pixels.extend(frame);
                }
                let input =
                    Tensor::<4>::from_data(TensorData::new(pixels, [end - start, channels, h, w]), device);
                let features = backbone.forward(input);
                values.extend(features.try_into_vec_as::<f32>().expect("float tensor data"));
            }
        }
        FeatureCache {
            dim,
            frames,
            views: count,
            values,
        }
    }

    /// Mean over dimensions of the per-dimension mean and standard deviation of the features
    /// (all views and frames): for the log, to show the input scale the head sees.
    pub fn scale_summary(&self) -> (f64, f64) {
        let rows = (self.values.len() / self.dim.max(1)).max(1) as f64;
        let (mut mean_sum, mut std_sum) = (0.0, 0.0);
        for d in 0..self.dim {
            let column = self.values.iter().skip(d).step_by(self.dim).map(|&v| v as f64);
            let (sum, sq) = column.fold((0.0, 0.0), |(s, q), v| (s + v, q + v * v));
            let mean = sum / rows;
            mean_sum += mean;
            std_sum += (sq / rows - mean * mean).max(0.0).sqrt();
        }
        (mean_sum / self.dim as f64, std_sum / self.dim as f64)
    }

    /// Feature vector of store frame `frame` in view `view`.
    pub fn row(&self, view: usize, frame: usize) -> &[f32] {
        let start = (view * self.frames + frame) * self.dim;
        &self.values[start..start + self.dim]
    }

    /// The features and targets of training samples `ids` of `data`.
    ///
    /// - returns features `[batch, T, dim]` (every clip reads one view, drawn from `rng`) and
    ///   targets `[batch, T, 7]`.
    pub fn batch(
        &self,
        data: &EpochData,
        ids: &[usize],
        rng: &mut impl Rng,
        device: &Device,
    ) -> (Tensor<3>, Tensor<3>) {
        let t = data.frames_per_sample();
        let mut features = Vec::with_capacity(ids.len() * t * self.dim);
        let mut targets = Vec::with_capacity(ids.len() * t * POSE_DIM);
        for &id in ids {
            let view = if self.views > 1 {
                rng.random_range(0..self.views)
            } else {
                0
            };
            for &frame in &data.samples[id] {
                features.extend_from_slice(self.row(view, frame));
                targets.extend_from_slice(&data.targets[frame]);
            }
        }
        let features = Tensor::from_data(TensorData::new(features, [ids.len(), t, self.dim]), device);
        let targets = Tensor::from_data(TensorData::new(targets, [ids.len(), t, POSE_DIM]), device);
        (features, targets)
    }
}

/// The feature cache of the training store for `network` (a VidLoc on an autodiff device; its
/// backbone runs in inference mode on `device`). Errors name the model kind when it is not VidLoc.
pub fn training_features(
    network: &Network,
    data: &EpochData,
    config: &crate::config::TrainConfig,
    rng: &mut impl Rng,
    device: &Device,
) -> Result<FeatureCache, String> {
    let Network::VidLoc(net) = network.valid() else {
        return Err("model.freeze_backbone needs a VidLoc model".into());
    };
    Ok(FeatureCache::compute(
        &net.backbone,
        &data.store,
        &FeatureViews {
            centre: pipeline::eval_view(config),
            augmented: data.view,
            channel_gain: data.channel_gain,
            count: config.train.feature_views,
        },
        rng,
        device,
    ))
}

/// The training loss of `network`'s head on a batch of features (dropout on, also on the
/// features themselves with probability `feature_dropout`).
///
/// - `features`: `[batch, T, dim]`, `targets`: `[batch, T, 7]`
/// - returns the scalar loss `[1]`; the backbone takes no part in it.
pub fn head_loss(
    network: &Network,
    features: Tensor<3>,
    targets: Tensor<3>,
    weights: LossWeights,
    feature_dropout: f64,
) -> Tensor<1> {
    let Network::VidLoc(net) = network else {
        unreachable!("the config validation admits only sequence models with a frozen backbone")
    };
    let features = dropout(features, feature_dropout, Stochastic::On);
    match head_forward(net, features, Stochastic::On) {
        SequenceOutput::Pose(poses) => pose_loss(poses, targets, weights),
        SequenceOutput::Mixture(mixture) => mixture_nll(&mixture, targets),
    }
}
