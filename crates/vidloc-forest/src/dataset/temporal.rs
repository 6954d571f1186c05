//! The temporal forest on a [`Dataset`]: every frame of a split localized with its distinct
//! hypotheses, then one choice per frame per sequence by the temporal model, with the motion
//! prior learned from the training split's ground-truth walks.
//!
//! The per-frame draws are [`super::localize_split`]'s (same seeds), so the plain forest's pose
//! of every frame is its hypothesis 0 here, and the two can be compared frame by frame.

use std::time::Instant;

use rayon::prelude::*;
use vidloc_data::{Dataset, Split};
use vidloc_geometry::{CamToWorld, Pose};

use super::{Localized, SequenceOf, checked_camera, frame_seed, load_rgbd, localize_each};
use crate::ForestError;
use crate::forest::{Forest, LocalizeConfig};
use crate::ransac::{HypothesesConfig, RansacHypotheses};
use crate::seed::derived_seed;
use crate::temporal::{MotionPrior, TemporalConfig, TemporalEstimate, candidates, choose_sequence};

/// One frame of a temporally localized sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct TemporalFrame {
    /// Frame number within its sequence.
    pub index: usize,
    /// RANSAC's winner (the plain forest's outcome) and runners-up.
    pub hypotheses: RansacHypotheses,
    /// The temporal model's choice.
    pub estimate: TemporalEstimate,
    /// Milliseconds spent decoding the frame's images.
    pub load_ms: f64,
    /// Milliseconds spent localizing it: forest, RANSAC with its runners-up, and the frame's
    /// share of the sequence's temporal choice.
    pub localize_ms: f64,
}

/// A temporally localized sequence, in frame order.
#[derive(Debug, Clone, PartialEq)]
pub struct TemporalSequence {
    /// Sequence name.
    pub sequence: String,
    /// One entry per frame.
    pub frames: Vec<TemporalFrame>,
}

/// The motion prior of `dataset`'s training walks (see [`MotionPrior::learn`]).
pub fn training_motion_prior(dataset: &Dataset) -> Result<MotionPrior, ForestError> {
    let walks: Vec<Vec<CamToWorld>> = dataset
        .sequences(Split::Train)
        .map(|s| s.frames.iter().map(|f| f.pose).collect())
        .collect();
    MotionPrior::learn(walks.iter().map(Vec::as_slice)).ok_or_else(|| {
        ForestError::InvalidConfig(format!(
            "{}: no training walk has two frames to learn the motion prior from",
            dataset.root.display()
        ))
    })
}

/// Localize every frame of `split` with its hypotheses and choose per sequence (offline, or
/// with `temporal.lag`). With `temporal.track`, a frame also refines the previous frame's
/// hypotheses, so a sequence's frames are localized in order (sequences in parallel); without,
/// frames in parallel, as [`super::localize_split`].
pub fn localize_split_temporal(
    forest: &Forest,
    dataset: &Dataset,
    split: Split,
    config: &LocalizeConfig,
    temporal: &TemporalConfig,
    prior: &MotionPrior,
    seed: u64,
) -> Result<Vec<TemporalSequence>, ForestError> {
    temporal.validate()?;
    let keep = &temporal.hypotheses;
    let sequences = if temporal.track {
        localize_tracking(forest, dataset, split, config, keep, seed)?
    } else {
        localize_each(forest, dataset, split, seed, |image, camera, seed| {
            forest.localize_hypotheses(image, camera, config, keep, &[], seed)
        })?
    };
    let mut chosen: Vec<TemporalSequence> = sequences
        .into_iter()
        .map(|(sequence, frames)| choose(sequence, frames, prior, temporal))
        .collect();
    if temporal.refine_pixels > 0 {
        refine_chosen(
            forest,
            dataset,
            split,
            config,
            temporal.refine_pixels,
            seed,
            &mut chosen,
        )?;
    }
    Ok(chosen)
}

/// Draws of the refinement's pixels (beside the frame's own seed).
const REFINE: u64 = 30;

/// The seed of the refinement's pixel draws of the frame whose draws use `frame_seed`.
pub fn refine_seed(frame_seed: u64) -> u64 {
    derived_seed(frame_seed, &[REFINE])
}

/// Every estimated frame's pose refined on up to `pixels` of its pixels (kept as it was where
/// the refined pose is not accepted); the frame's decoding and refining times are added to its.
fn refine_chosen(
    forest: &Forest,
    dataset: &Dataset,
    split: Split,
    config: &LocalizeConfig,
    pixels: usize,
    seed: u64,
    sequences: &mut [TemporalSequence],
) -> Result<(), ForestError> {
    let (intrinsics, camera) = checked_camera(forest, dataset)?;
    let units = dataset.depth_units_per_metre();
    for ((s, seq), chosen) in dataset.sequences(split).enumerate().zip(sequences.iter_mut()) {
        seq.frames
            .par_iter()
            .zip(chosen.frames.par_iter_mut())
            .try_for_each(|(frame, out)| {
                let Some(pose) = out.estimate.pose else {
                    return Ok(());
                };
                let t0 = Instant::now();
                let image = load_rgbd(frame, &intrinsics, units)?;
                let t1 = Instant::now();
                let draws = refine_seed(frame_seed(seed, s, frame.index));
                if let Some(refined) = forest.refine(&image, &camera, config, pixels, &pose, draws) {
                    out.estimate.pose = Some(refined.pose);
                }
                out.load_ms += 1e3 * (t1 - t0).as_secs_f64();
                out.localize_ms += 1e3 * t1.elapsed().as_secs_f64();
                Ok::<(), ForestError>(())
            })?;
    }
    Ok(())
}

/// Every sequence's frames in order, each with the previous frame's accepted hypotheses as
/// priors; seeds and timings as [`super::localize_split`].
fn localize_tracking(
    forest: &Forest,
    dataset: &Dataset,
    split: Split,
    config: &LocalizeConfig,
    keep: &HypothesesConfig,
    seed: u64,
) -> Result<Vec<SequenceOf<RansacHypotheses>>, ForestError> {
    let (intrinsics, camera) = checked_camera(forest, dataset)?;
    let units = dataset.depth_units_per_metre();
    let bar = vidloc_data::progress::bar(dataset.frame_count(split) as u64, "localizing");
    let sequences: Vec<_> = dataset.sequences(split).enumerate().collect();
    let out = sequences
        .par_iter()
        .map(|&(s, seq)| {
            let mut frames: Vec<Localized<RansacHypotheses>> = Vec::with_capacity(seq.frames.len());
            for frame in &seq.frames {
                let t0 = Instant::now();
                let image = load_rgbd(frame, &intrinsics, units)?;
                let t1 = Instant::now();
                let priors: Vec<Pose> = frames
                    .last()
                    .map(|f| f.result.accepted().map(|p| p.pose.0).collect())
                    .unwrap_or_default();
                let result = forest.localize_hypotheses(
                    &image,
                    &camera,
                    config,
                    keep,
                    &priors,
                    frame_seed(seed, s, frame.index),
                );
                let t2 = Instant::now();
                bar.inc(1);
                frames.push(Localized {
                    index: frame.index,
                    result,
                    load_ms: 1e3 * (t1 - t0).as_secs_f64(),
                    localize_ms: 1e3 * (t2 - t1).as_secs_f64(),
                });
            }
            Ok((seq.name.clone(), frames))
        })
        .collect::<Result<Vec<_>, ForestError>>()?;
    bar.finish_and_clear();
    Ok(out)
}

fn choose(
    sequence: String,
    frames: Vec<Localized<RansacHypotheses>>,
    prior: &MotionPrior,
    temporal: &TemporalConfig,
) -> TemporalSequence {
    let start = Instant::now();
    let cands: Vec<_> = frames.iter().map(|f| candidates(&f.result)).collect();
    let estimates = choose_sequence(&cands, prior, temporal);
    let share_ms = 1e3 * start.elapsed().as_secs_f64() / frames.len().max(1) as f64;
    TemporalSequence {
        sequence,
        frames: frames
            .into_iter()
            .zip(estimates)
            .map(|(f, estimate)| TemporalFrame {
                index: f.index,
                hypotheses: f.result,
                estimate,
                load_ms: f.load_ms,
                localize_ms: f.localize_ms + share_ms,
            })
            .collect(),
    }
}
