//! What one epoch iterates over: training samples (clips, or single frames for PoseNet) as
//! indices into the decoded frame store, their pose targets, and the validation sequences.
//!
//! Which training frames are trained on and which validate is [`vidloc_data::holdout`]'s rule
//! (`data.validation`; by default the last 10 % of every training sequence is held out), the
//! same rule evaluation uses for its own selections. Held-out frames stay in the training store
//! (decoded once), they are just never part of a training sample.

use std::ops::Range;
use std::path::Path;
use std::sync::Arc;

use burn::prelude::*;
use rand::Rng;
use vidloc_data::cache::{CacheStatus, FrameStore};
use vidloc_data::clips::{self, ClipSpec};
use vidloc_data::holdout::{HoldOut, Validation};
use vidloc_data::image::View;
use vidloc_data::{DataError, Dataset, PoseStats, Split};
use vidloc_geometry::CamToWorld;

use crate::config::TrainConfig;
use crate::heads::POSE_DIM;
use crate::model::PoseNormalizer;
use crate::pipeline;

/// Frames of one validation sequence inside a store.
#[derive(Debug, Clone)]
pub struct ValidationSequence {
    pub name: String,
    /// Frame range in the store.
    pub range: Range<usize>,
    /// Ground truth per frame of the range.
    pub poses: Vec<CamToWorld>,
}

/// Validation frames: a store (shared with training for held-out training frames) and
/// sequences (none under `data.validation = "none"`).
#[derive(Debug, Clone)]
pub struct ValidationSet {
    pub store: Arc<FrameStore>,
    pub sequences: Vec<ValidationSequence>,
    /// What validates, for the log ([`HoldOut::description`]).
    pub description: String,
    /// Set when the test split validates; the trainer logs it.
    pub warning: Option<String>,
}

/// Everything the epochs need.
#[derive(Debug)]
pub struct EpochData {
    pub store: Arc<FrameStore>,
    /// Normalised 7-D target per store frame.
    pub targets: Vec<[f32; POSE_DIM]>,
    /// Store indices of each sample (a clip of `T` frames, or one frame).
    pub samples: Vec<Vec<usize>>,
    pub view: View,
    /// Per-channel colour gain amplitude (`augment.channel_gain`, 0 when off or no colour).
    pub channel_gain: f32,
    pub validation: ValidationSet,
    pub normalizer: PoseNormalizer,
    /// Whether the training store was decoded now or read from the cache.
    pub cache_status: CacheStatus,
    /// Names of the sequences trained on.
    pub train_sequences: Vec<String>,
}

fn poses(dataset: &Dataset, split: Split) -> Vec<CamToWorld> {
    dataset.frames(split).map(|f| f.pose).collect()
}

/// Loads (or builds) the caches and cuts the samples. `stats` overrides the statistics (resume
/// reuses the saved ones).
pub fn prepare(
    config: &TrainConfig,
    dataset: &Dataset,
    cache_dir: &Path,
    stats: Option<PoseStats>,
) -> Result<EpochData, DataError> {
    let first = dataset
        .frames(Split::Train)
        .next()
        .ok_or_else(|| DataError::File {
            path: dataset.root.clone(),
            reason: "the dataset has no training frames".into(),
        })?;
    let spec = pipeline::store_spec(config, first)?;
    let (store, cache_status) = FrameStore::open_or_build(dataset, Split::Train, &spec, cache_dir)?;
    let store = Arc::new(store);
    let train_poses = poses(dataset, Split::Train);

    let hold_out = HoldOut::new(dataset, &config.data.validation)?;
    let store_range = |name: &str, part: &Range<usize>| -> Range<usize> {
        let (_, range) = store
            .sequence_ranges()
            .iter()
            .find(|(n, _)| n == name)
            .expect("the hold-out names training sequences of the store");
        range.start + part.start..range.start + part.end
    };
    let train_ranges: Vec<(String, Range<usize>)> = hold_out
        .train
        .iter()
        .filter(|p| !p.frames.is_empty())
        .map(|p| (p.name.clone(), store_range(&p.name, &p.frames)))
        .collect();
    let validation = match &hold_out.validation {
        Validation::HeldOut(parts) => ValidationSet {
            store: store.clone(),
            sequences: parts
                .iter()
                .map(|p| {
                    let range = store_range(&p.name, &p.frames);
                    ValidationSequence {
                        name: p.name.clone(),
                        poses: train_poses[range.clone()].to_vec(),
                        range,
                    }
                })
                .collect(),
            description: hold_out.description.clone(),
            warning: None,
        },
        Validation::TestSplit => ValidationSet {
            warning: hold_out.warning.clone(),
            ..test_validation(dataset, &spec, cache_dir)?
        },
        Validation::None => ValidationSet {
            store: store.clone(),
            sequences: Vec::new(),
            description: hold_out.description.clone(),
            warning: None,
        },
    };

    let positions: Vec<[f64; 3]> = train_ranges
        .iter()
        .flat_map(|(_, r)| train_poses[r.clone()].iter().map(CamToWorld::position))
        .collect();
    let stats = match stats {
        Some(stats) => stats,
        None => PoseStats::from_positions(&positions).ok_or_else(|| DataError::File {
            path: dataset.root.clone(),
            reason: "no training frames left after holding out the validation frames".into(),
        })?,
    };
    let normalizer = PoseNormalizer { stats };
    let targets = train_poses.iter().map(|p| normalizer.target(p)).collect();

    let spec = if config.model.kind.is_sequence() {
        ClipSpec {
            length: config.clip.length,
            stride: config.clip.stride,
            skip: config.clip.skip,
        }
    } else {
        ClipSpec {
            length: 1,
            stride: 1,
            skip: 1,
        }
    };
    let mut samples = Vec::new();
    for (name, range) in &train_ranges {
        let windows = clips::training_windows(range.len(), &spec).map_err(|e| DataError::Clip {
            what: format!("training sequence {name} ({} frames trained on)", range.len()),
            reason: e.to_string(),
        })?;
        samples.extend(
            windows
                .into_iter()
                .map(|w| w.into_iter().map(|i| range.start + i).collect::<Vec<_>>()),
        );
    }
    if samples.is_empty() {
        return Err(DataError::File {
            path: dataset.root.clone(),
            reason: "no training samples".into(),
        });
    }
    Ok(EpochData {
        store,
        targets,
        samples,
        view: pipeline::train_view(config),
        channel_gain: if config.augment.enabled && config.data.input.uses_color() {
            config.augment.channel_gain
        } else {
            0.0
        },
        validation,
        normalizer,
        cache_status,
        train_sequences: train_ranges.into_iter().map(|(n, _)| n).collect(),
    })
}

fn test_validation(
    dataset: &Dataset,
    spec: &vidloc_data::image::StoreSpec,
    cache_dir: &Path,
) -> Result<ValidationSet, DataError> {
    let (store, _) = FrameStore::open_or_build(dataset, Split::Test, spec, cache_dir)?;
    let test_poses = poses(dataset, Split::Test);
    let sequences = store
        .sequence_ranges()
        .iter()
        .map(|(name, range)| ValidationSequence {
            name: name.clone(),
            range: range.clone(),
            poses: test_poses[range.clone()].to_vec(),
        })
        .collect();
    Ok(ValidationSet {
        store: Arc::new(store),
        sequences,
        description: "test split".into(),
        warning: None,
    })
}

impl EpochData {
    /// Frames a sample holds (`T`, or 1 for PoseNet).
    pub fn frames_per_sample(&self) -> usize {
        self.samples[0].len()
    }

    /// The input and target tensors of the samples `ids`.
    ///
    /// - returns clips `[batch, T, C, H, W]` and targets `[batch, T, 7]`; every clip draws one crop
    ///   position and one colour jitter from `rng` for all its frames.
    pub fn batch(&self, ids: &[usize], rng: &mut impl Rng, device: &Device) -> (Tensor<5>, Tensor<3>) {
        let t = self.frames_per_sample();
        let mode = self.store.spec().mode;
        let (w, h) = (self.view.width as usize, self.view.height as usize);
        let mut pixels = Vec::with_capacity(ids.len() * t * mode.channels() * w * h);
        let mut targets = Vec::with_capacity(ids.len() * t * POSE_DIM);
        for &id in ids {
            let clip = &self.samples[id];
            let mut clip_pixels = self.store.clip_tensor(clip, &self.view, rng);
            if self.channel_gain > 0.0 {
                let a = self.channel_gain;
                let gains = std::array::from_fn(|_| rng.random_range(1.0 - a..=1.0 + a));
                pipeline::apply_channel_gains(&mut clip_pixels, mode.channels(), w * h, gains);
            }
            pixels.extend(clip_pixels);
            for &frame in clip {
                targets.extend_from_slice(&self.targets[frame]);
            }
        }
        let clips = Tensor::from_data(
            TensorData::new(pixels, [ids.len(), t, mode.channels(), h, w]),
            device,
        );
        let targets = Tensor::from_data(TensorData::new(targets, [ids.len(), t, POSE_DIM]), device);
        (clips, targets)
    }
}
