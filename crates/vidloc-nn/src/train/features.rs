//! Frozen-backbone training (`model.freeze_backbone = true`): the CNN — pretrained weights
//! (`model.weights`, e.g. ImageNet EfficientNet-Lite0) or the backbone of a trained run
//! (`model.init_backbone_from`, typically PoseNet) — is kept fixed and only the head is trained:
//! VidLoc's sequence head (BiLSTM + linear, or the mixture output), or PoseNet's regressor.
//!
//! Why: trained end to end on a CPU, VidLoc gets few optimiser steps — every step runs the CNN
//! forward and backward over every frame of every clip — and its BiLSTM, starting from scratch,
//! never learns to use the temporal context. With the backbone frozen, every training frame's
//! feature vector is computed **once** ([`FeatureCache::compute`], inference mode, so batch norm
//! uses its running statistics and none of them change) and a step costs only the head: long
//! clips (`clip.length` 50–100 with `clip.skip`) and thousands of steps become cheap.
//!
//! The network that is trained and checkpointed is still the whole network (backbone + head):
//! the loss depends on the head alone, so the backbone gets no gradient, Adam leaves it untouched
//! and the saved backbone is bit-identical to its source. Prediction
//! ([`crate::inference::TrainedModel`]) loads it like any other run.
//!
//! **Disk cache.** The features are written to the frame cache directory
//! (`features-<hash>.f32` + `.json`) and read back by any later run whose key matches: the
//! content hash of the backbone's source file (the weights file, or the source run's checkpoint
//! model), the backbone architecture and feature grid, the decoded frames' key (dataset frames,
//! input mode, stored resolution), both views, the channel gain, the number of views and — only
//! when there are augmented views, whose draws depend on it — the seed. So a second config on
//! the same data with another head, learning rate or clip length computes nothing, and other
//! weights recompute. Both files are written atomically, the `.json` last.

use std::io::Read;
use std::path::{Path, PathBuf};

use burn::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_cache::{CacheKey, CacheStatus, FrameStore, Lookup, content_hash};
use vidloc_data::image::View;
use vidloc_data::integrity::{Digest, content_mismatch, mismatch};
use vidloc_data::{DataError, Dataset, Split};

use crate::backbone::Backbone;
use crate::config::TrainConfig;
use crate::heads::{POSE_DIM, Stochastic, dropout};
use crate::loss::{LossWeights, mixture_nll, pose_loss};
use crate::model::{Network, SequenceOutput, head_forward};
use crate::pipeline;
use crate::train::samples::EpochData;

/// Frames per backbone pass when features are computed.
const FRAMES_PER_PASS: usize = 64;
/// Feature values per piece when the cache file is written or read (1 MiB).
const VALUES_PER_PIECE: usize = 1 << 18;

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
    ) -> Result<FeatureCache, DataError> {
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
                    let mut frame = store.tensor(i, view, rng)?;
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
        Ok(FeatureCache {
            dim,
            frames,
            views: count,
            values,
        })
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
        let t = data.samples[ids[0]].len();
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

/// Bumped whenever the feature file format or the key changes (2: the content digest).
const FEATURE_FORMAT: u32 = 2;

/// What identifies a feature cache on disk (see the module documentation).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FeatureKey {
    pub version: u32,
    /// Content hash of the file the backbone's weights come from.
    pub backbone_source: String,
    /// Architecture and feature grid.
    pub backbone: String,
    /// The decoded training frames (dataset frames, input mode, stored resolution).
    pub frames: CacheKey,
    pub centre: View,
    pub augmented: View,
    pub channel_gain: f32,
    pub views: usize,
    /// The seed of the augmented views' draws (absent with a single, centre view).
    pub seed: Option<u64>,
}

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct FeatureHeader {
    key: FeatureKey,
    dim: usize,
    frames: usize,
    /// Digest of the `.f32` file ([`vidloc_data::integrity`]).
    content: Digest,
}

impl FeatureKey {
    fn file_stem(&self) -> String {
        let json = serde_json::to_string(self).expect("a feature key serialises");
        format!("features-{}", content_hash(json.as_bytes()))
    }
}

impl FeatureCache {
    fn read(key: &FeatureKey, data_path: &Path, json_path: &Path) -> Lookup<FeatureCache> {
        let (Ok(text), true) = (std::fs::read_to_string(json_path), data_path.is_file()) else {
            return Lookup::Absent;
        };
        let header: FeatureHeader = match serde_json::from_str(&text) {
            Ok(h) => h,
            Err(e) => {
                return Lookup::Damaged(format!("{}: unreadable cache header ({e})", json_path.display()));
            }
        };
        if header.key != *key {
            return Lookup::Absent;
        }
        let expected = header.dim * header.frames * key.views * 4;
        let Ok(mut file) = std::fs::File::open(data_path) else {
            return Lookup::Absent;
        };
        let len = file.metadata().map_or(0, |m| m.len());
        let damaged = |read: u64| {
            Lookup::Damaged(content_mismatch(data_path, read, expected as u64, header.content).to_string())
        };
        if len != expected as u64 {
            return damaged(len);
        }
        // In pieces (whole values: both sizes are multiples of 4), so that the features are never
        // held twice.
        let mut digest = Digest::builder();
        let mut values = Vec::with_capacity(expected / 4);
        let mut piece = vec![0u8; 4 * VALUES_PER_PIECE];
        let mut left = expected;
        while left > 0 {
            let n = left.min(piece.len());
            if let Err(e) = file.read_exact(&mut piece[..n]) {
                let detail = format!("unreadable after {} bytes: {e}", expected - left);
                return Lookup::Damaged(mismatch(data_path, detail).to_string());
            }
            digest.update(&piece[..n]);
            values.extend(
                piece[..n]
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            );
            left -= n;
        }
        if digest.finish() != header.content {
            return damaged(expected as u64);
        }
        Lookup::Found(FeatureCache {
            dim: header.dim,
            frames: header.frames,
            views: key.views,
            values,
        })
    }

    fn write(&self, key: &FeatureKey, data_path: &Path, json_path: &Path) -> Result<(), DataError> {
        // In pieces, so that the features are never held twice.
        let mut digest = Digest::builder();
        vidloc_data::atomic::write_atomic(data_path, |w| {
            let mut piece = Vec::with_capacity(4 * VALUES_PER_PIECE);
            for values in self.values.chunks(VALUES_PER_PIECE) {
                piece.clear();
                piece.extend(values.iter().flat_map(|v| v.to_le_bytes()));
                digest.update(&piece);
                w.write_all(&piece)?;
            }
            Ok(())
        })?;
        let header = FeatureHeader {
            key: key.clone(),
            dim: self.dim,
            frames: self.frames,
            content: digest.finish(),
        };
        let json =
            serde_json::to_string_pretty(&header).map_err(|e| DataError::file(json_path, e.to_string()))?;
        vidloc_data::atomic::write_bytes_atomic(json_path, json.as_bytes())
    }
}

/// The frozen backbone of `network` (either kind).
fn backbone_of(network: &Network) -> Backbone {
    match network.valid() {
        Network::PoseNet(net) => net.backbone,
        Network::VidLoc(net) => net.backbone,
    }
}

/// The feature cache of the training store for `network` (on an autodiff device; its backbone
/// runs in inference mode on `device`): read from `cache_dir` when a cache with the same key is
/// there, otherwise computed and written. `source` is the file the backbone's weights came
/// from. Returns where the features came from and the cache file.
#[allow(clippy::too_many_arguments)]
pub fn training_features(
    network: &Network,
    data: &EpochData,
    config: &TrainConfig,
    dataset: &Dataset,
    source: &Path,
    cache_dir: &Path,
    device: &Device,
) -> Result<(FeatureCache, CacheStatus, PathBuf), DataError> {
    // Before the cache lookup, whether or not the features are then computed: `valid()` maps
    // every parameter of the network, which materialises the head's lazily initialised ones
    // from the device generator as seeded by the trainer. Taken after a cache hit instead, the
    // head would be initialised later, from other draws, and a run reading the cache would not
    // train as the run that wrote it (test: `pretrained_features_are_cached_reused_…`).
    let backbone = backbone_of(network);
    let source_bytes = std::fs::read(source).map_err(|e| DataError::io(source, e))?;
    let views = FeatureViews {
        centre: pipeline::eval_view(config),
        augmented: data.view,
        channel_gain: data.channel_gain,
        count: config.train.feature_views.max(1),
    };
    let key = FeatureKey {
        version: FEATURE_FORMAT,
        backbone_source: content_hash(&source_bytes),
        backbone: format!(
            "{:?}, grid {:?}",
            config.model.backbone_kind(),
            config.model.feature_grid
        ),
        frames: CacheKey::new(dataset, Split::Train, data.store.spec())?,
        centre: views.centre,
        augmented: views.augmented,
        channel_gain: views.channel_gain,
        views: views.count,
        seed: (views.count > 1).then_some(config.seed),
    };
    let stem = key.file_stem();
    let data_path = cache_dir.join(format!("{stem}.f32"));
    let json_path = cache_dir.join(format!("{stem}.json"));
    let damaged = match FeatureCache::read(&key, &data_path, &json_path) {
        Lookup::Found(cache) => return Ok((cache, CacheStatus::Loaded, data_path)),
        Lookup::Absent => None,
        Lookup::Damaged(reason) => Some(reason),
    };
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    rng.set_stream(2);
    let cache = FeatureCache::compute(&backbone, &data.store, &views, &mut rng, device)?;
    std::fs::create_dir_all(cache_dir).map_err(|e| DataError::io(cache_dir, e))?;
    cache.write(&key, &data_path, &json_path)?;
    Ok((cache, CacheStatus::after_lookup(damaged), data_path))
}

/// The training loss of `network`'s head on a batch of features (dropout on, also on the
/// features themselves with probability `feature_dropout`).
///
/// - `features`: `[batch, T, dim]` (PoseNet: `T = 1`), `targets`: `[batch, T, 7]`
/// - returns the scalar loss `[1]`; the backbone takes no part in it.
pub fn head_loss(
    network: &Network,
    features: Tensor<3>,
    targets: Tensor<3>,
    weights: LossWeights,
    feature_dropout: f64,
) -> Tensor<1> {
    let features = dropout(features, feature_dropout, Stochastic::On);
    match network {
        Network::PoseNet(net) => {
            let [batch, time, dim] = features.dims();
            let poses = net
                .head
                .forward(features.reshape([batch * time, dim]), Stochastic::On)
                .reshape([batch, time, POSE_DIM]);
            pose_loss(poses, targets, weights)
        }
        Network::VidLoc(net) => match head_forward(net, features, Stochastic::On) {
            SequenceOutput::Pose(poses) => pose_loss(poses, targets, weights),
            SequenceOutput::Mixture(mixture) => mixture_nll(&mixture, targets),
        },
    }
}
