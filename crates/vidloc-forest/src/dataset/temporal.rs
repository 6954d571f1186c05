//! The temporal forest on a [`Dataset`]: every frame of a split localized with its distinct
//! hypotheses, then one choice per frame per sequence by the temporal model, with the motion
//! prior learned from the training split's ground-truth walks.
//!
//! The per-frame draws are [`super::localize_split`]'s (same seeds), so the plain forest's pose
//! of every frame is its hypothesis 0 here, and the two can be compared frame by frame.

use std::time::Instant;

use vidloc_data::{Dataset, Split};
use vidloc_geometry::CamToWorld;

use super::{Localized, localize_each};
use crate::ForestError;
use crate::forest::{Forest, LocalizeConfig};
use crate::ransac::RansacHypotheses;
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
/// with `temporal.lag`).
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
    let sequences = localize_each(forest, dataset, split, seed, |image, camera, seed| {
        forest.localize_hypotheses(image, camera, config, &temporal.hypotheses, seed)
    })?;
    Ok(sequences
        .into_iter()
        .map(|(sequence, frames)| choose(sequence, frames, prior, temporal))
        .collect())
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
