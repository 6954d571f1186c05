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
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use vidloc_cache::{CacheStatus, FrameStore};
use vidloc_data::clips::{self, ClipSpec, Fit};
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
    /// Sequences trained on shorter clips than configured, or left out (lines for the log;
    /// those starting `warning:` are also printed when the log is not echoed).
    pub notes: Vec<String>,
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

    let specs: Vec<ClipSpec> = if config.model.kind.is_sequence() {
        config
            .clip
            .training_lengths()
            .into_iter()
            .map(|length| ClipSpec {
                length,
                stride: config.clip.stride,
                skip: config.clip.skip,
            })
            .collect()
    } else {
        vec![ClipSpec {
            length: 1,
            stride: 1,
            skip: 1,
        }]
    };
    let min_length = if config.model.kind.is_sequence() { 2 } else { 1 };
    let mut samples = Vec::new();
    let mut notes = Vec::new();
    for spec in &specs {
        for (name, range) in &train_ranges {
            let fitted = match clips::fit_clips(range.len(), spec, min_length) {
                Fit::Whole(fitted) => fitted,
                Fit::Shortened(fitted) => {
                    notes.push(format!(
                        "training sequence {name}: {} frames trained on, fewer than a clip of {} frames with \
                         skip {} spans; trained on clips of {} frames with skip {} instead",
                        range.len(),
                        spec.length,
                        spec.skip,
                        fitted.length,
                        fitted.skip
                    ));
                    fitted
                }
                Fit::TooShort => {
                    // Too short for every clip length alike (a clip has at least `min_length`
                    // frames): one warning per sequence.
                    let warning = format!(
                        "warning: training sequence {name} left out: {} frame(s) trained on, too few for a \
                         clip of {min_length} ({} frames not used)",
                        range.len(),
                        range.len()
                    );
                    if !notes.contains(&warning) {
                        notes.push(warning);
                    }
                    continue;
                }
            };
            let windows = clips::training_windows(range.len(), &fitted).map_err(|e| DataError::Clip {
                what: format!("training sequence {name} ({} frames trained on)", range.len()),
                reason: e.to_string(),
            })?;
            samples.extend(
                windows
                    .into_iter()
                    .map(|w| w.into_iter().map(|i| range.start + i).collect::<Vec<_>>()),
            );
        }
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
        notes,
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
    /// Frames of all samples together (a sample is a clip of `T` frames, or one frame for
    /// PoseNet; with several `clip.train_lengths` the clips differ, see [`EpochData::batches`]).
    pub fn frames_total(&self) -> usize {
        self.samples.iter().map(Vec::len).sum()
    }

    /// Adam steps of one epoch: the number of [`EpochData::batches`], which does not depend on
    /// the order or the generator (only on how many samples each clip length has).
    pub fn steps_per_epoch(&self, batch_size: usize) -> usize {
        let order: Vec<usize> = (0..self.samples.len()).collect();
        let mut any = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        self.batches(&order, batch_size, &mut any).len()
    }

    /// The epoch's batches of `batch_size` sample ids, in `order` (see [`batches_by_length`]).
    pub fn batches(&self, order: &[usize], batch_size: usize, rng: &mut impl Rng) -> Vec<Vec<usize>> {
        batches_by_length(&self.samples, order, batch_size, rng)
    }

    /// The input and target tensors of the samples `ids`.
    ///
    /// - returns clips `[batch, T, C, H, W]` and targets `[batch, T, 7]`; every clip draws one crop
    ///   position and one colour jitter from `rng` for all its frames.
    pub fn batch(
        &self,
        ids: &[usize],
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<(Tensor<5>, Tensor<3>), DataError> {
        let t = self.samples[ids[0]].len();
        let mode = self.store.spec().mode;
        let (w, h) = (self.view.width as usize, self.view.height as usize);
        let mut pixels = Vec::with_capacity(ids.len() * t * mode.channels() * w * h);
        let mut targets = Vec::with_capacity(ids.len() * t * POSE_DIM);
        for &id in ids {
            let clip = &self.samples[id];
            let mut clip_pixels = self.store.clip_tensor(clip, &self.view, rng)?;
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
        Ok((clips, targets))
    }
}

/// Batches of at most `batch_size` ids of `samples`, taken in `order` (a permutation of the
/// ids). When every sample has the same length these are `order`'s consecutive chunks (as
/// before several clip lengths existed: same seed, same batches); with several lengths each
/// batch holds samples of one length (a tensor has one `T`): the ids of each length keep
/// `order`'s order and are chunked, and the batches are shuffled by `rng` so the lengths
/// interleave.
pub fn batches_by_length(
    samples: &[Vec<usize>],
    order: &[usize],
    batch_size: usize,
    rng: &mut impl Rng,
) -> Vec<Vec<usize>> {
    let mut lengths: Vec<usize> = samples.iter().map(Vec::len).collect();
    lengths.sort_unstable();
    lengths.dedup();
    if lengths.len() <= 1 {
        return order.chunks(batch_size).map(<[usize]>::to_vec).collect();
    }
    let mut batches: Vec<Vec<usize>> = Vec::new();
    for t in lengths {
        let ids: Vec<usize> = order
            .iter()
            .copied()
            .filter(|&id| samples[id].len() == t)
            .collect();
        batches.extend(ids.chunks(batch_size).map(<[usize]>::to_vec));
    }
    batches.shuffle(rng);
    batches
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn one_length_keeps_the_order_and_several_lengths_never_share_a_batch() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let same: Vec<Vec<usize>> = (0..7).map(|i| vec![i, i + 1]).collect();
        let order = [3, 0, 6, 1, 5, 2, 4];
        assert_eq!(
            batches_by_length(&same, &order, 3, &mut rng),
            [vec![3, 0, 6], vec![1, 5, 2], vec![4]]
        );

        // Ids 0..5 are clips of 2 frames, 5..9 clips of 4.
        let mixed: Vec<Vec<usize>> = (0..9).map(|i| vec![0; if i < 5 { 2 } else { 4 }]).collect();
        let order = [8, 0, 5, 1, 2, 7, 3, 6, 4];
        let batches = batches_by_length(&mixed, &order, 2, &mut rng);
        assert_eq!(batches.len(), 3 + 2);
        for b in &batches {
            assert!(
                b.len() <= 2 && b.iter().all(|&id| mixed[id].len() == mixed[b[0]].len()),
                "{b:?}"
            );
        }
        let mut all: Vec<usize> = batches.concat();
        all.sort_unstable();
        assert_eq!(all, (0..9).collect::<Vec<_>>(), "every id once");
        // Within a length, `order`'s order, cut into consecutive chunks.
        let mut short: Vec<&Vec<usize>> = batches.iter().filter(|b| b[0] < 5).collect();
        short.sort_by_key(|b| order.iter().position(|&o| o == b[0]));
        let expected: Vec<usize> = order.iter().copied().filter(|&id| id < 5).collect();
        assert_eq!(short.into_iter().flatten().copied().collect::<Vec<_>>(), expected);
    }
}
