//! Temporal SCoRe Forest: one pose per frame of a sequence chosen among each frame's RANSAC
//! hypotheses so that the trajectory is one a camera can walk.
//!
//! Why: a single RGB-D frame inside one of two identical rooms is explained equally well by a
//! pose in either, and the forest picks the wrong twin about half the time; the frames before
//! and after (entering from a distinctive corridor) say which room it is, as VidLoc's clips do
//! for the networks. The forest keeps its best distinct hypotheses per frame
//! ([`crate::ransac::alternatives`]); this module chooses among them:
//!
//! * [`motion`]: the prior on the relative pose of two chosen frames, with translation and
//!   rotation step scales learned from the training walks' ground truth;
//! * [`lattice`]: the hidden Markov model over the hypotheses (observation: the hypothesis'
//!   inlier share; transition: the motion prior; a frame may choose none at a fixed cost),
//!   solved by Viterbi, offline or with a fixed lag for streaming;
//! * [`bridge`]: frames without a choice get the pose interpolated between their chosen
//!   neighbours when the gap is short, and no estimate otherwise.
//!
//! The chosen pose is then refined on more of the frame's pixels than RANSAC drew
//! ([`TemporalConfig::refine_pixels`]), its inliers weighted by how well they fit
//! ([`crate::ransac::refine_pose`]): RANSAC needs few pixels to find the room, the pose's
//! precision grows with the inliers it is fitted on.

pub mod bridge;
pub mod lattice;
pub mod motion;

use vidloc_geometry::CamToWorld;

use crate::ForestError;
use crate::ransac::{HypothesesConfig, RansacHypotheses};
pub use bridge::{TemporalEstimate, TemporalSource};
pub use lattice::Lattice;
pub use motion::MotionPrior;

/// How the temporal model chooses (data: `vidloc forest eval` options and the demo plan's
/// `[forest.temporal_model]`, where keys left out keep their defaults).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TemporalConfig {
    /// The hypotheses each frame keeps.
    pub hypotheses: HypothesesConfig,
    /// Whether a frame also refines the previous frame's hypotheses on its pixels and keeps the
    /// poses it accepts (the frames of a sequence are then localized in order).
    pub track: bool,
    /// The chosen (or bridged) pose of a frame is refined on up to this many of its pixels
    /// with depth, RANSAC having drawn fewer (0: not refined).
    pub refine_pixels: usize,
    /// Log-likelihood of a chosen hypothesis per unit of inlier share (inliers / pixels).
    pub observation_weight: f64,
    /// Cost of a frame without a choice.
    pub skip_cost: f64,
    /// Two choices at most this many frames without a choice apart are linked by the motion
    /// prior; after a longer gap the trajectory starts afresh.
    pub max_gap: usize,
    /// Gaps of at most this many frames between two choices are bridged by interpolation (at
    /// most `max_gap`); frames in longer gaps have no estimate.
    pub bridge_frames: usize,
    /// Frames after a frame that a streaming choice waits for (`None`: the whole sequence,
    /// offline; `Some(0)`: the forward filter only).
    pub lag: Option<usize>,
}

impl Default for TemporalConfig {
    /// Chosen on held-out training walks, never on a test split: the demo's aliased scene
    /// (seed 0) with a forest trained on walks 1–12 and the temporal model evaluated on walks
    /// 13–16 (observation weight 5/10/20, skip cost 1/2/4, maximum gap 10/50, bridged gaps
    /// 5/10/20 frames: median on the twin-room frames 8.7 m with gaps of 10 frames, 0.22 m with
    /// 50, 0.083 m bridging 20). The 8 hypotheses 0.3 m / 15° apart were set beforehand, not
    /// tuned. The refinement's pixels (the same held-out walks, seeds 0 and 1, the demo's
    /// aliased forest with 1000 pixels per frame; per-frame time against the plain forest's, one
    /// thread, interleaved runs): 1000: 79.7 / 88.7 % within 5 cm / 5°, 1.15×; 1500: 79.8 /
    /// 88.9 %, 1.22–1.23×; 2048: 80.6 / 89.4 %, 1.33–1.38×; 4096: 80.5 / 90.3 %, 1.44–1.50×
    /// (without refinement 1.00×): 1500 is the most within 1.3× of the plain forest's time.
    fn default() -> Self {
        TemporalConfig {
            hypotheses: HypothesesConfig::default(),
            track: true,
            refine_pixels: 1500,
            observation_weight: 20.0,
            skip_cost: 4.0,
            max_gap: 50,
            bridge_frames: 20,
            lag: None,
        }
    }
}

impl TemporalConfig {
    /// Checks what the types cannot express.
    pub fn validate(&self) -> Result<(), ForestError> {
        let bad = |m: &str| Err(ForestError::InvalidConfig(m.to_string()));
        let h = &self.hypotheses;
        if h.count == 0 {
            return bad("at least one hypothesis per frame");
        }
        let non_negative = |x: f64| x.is_finite() && x >= 0.0;
        if !(non_negative(h.min_translation_m) && non_negative(h.min_rotation_deg)) {
            return bad("the distinct-hypothesis distances must be non-negative numbers");
        }
        if !(non_negative(self.observation_weight) && non_negative(self.skip_cost)) {
            return bad("the observation weight and skip cost must be non-negative numbers");
        }
        if self.bridge_frames > self.max_gap {
            return bad("bridged gaps must not be longer than the motion prior's maximum gap");
        }
        Ok(())
    }
}

/// One hypothesis of a frame as the temporal model sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// Camera-to-world pose.
    pub pose: CamToWorld,
    /// Inlier share, in [0, 1].
    pub score: f64,
}

/// A frame's accepted hypotheses as candidates.
pub fn candidates(hypotheses: &RansacHypotheses) -> Vec<Candidate> {
    hypotheses
        .accepted()
        .map(|p| Candidate {
            pose: p.pose,
            score: p.inliers as f64 / p.observations.max(1) as f64,
        })
        .collect()
}

/// The temporal choice for every frame of one sequence (`frames[t]`: frame `t`'s candidates),
/// offline or with `config.lag`.
pub fn choose_sequence(
    frames: &[Vec<Candidate>],
    prior: &MotionPrior,
    config: &TemporalConfig,
) -> Vec<TemporalEstimate> {
    let mut lattice = Lattice::new(*prior, config.clone());
    for f in frames {
        lattice.push(f.clone());
    }
    match config.lag {
        None => lattice.offline(),
        Some(lag) => (0..frames.len()).map(|t| lattice.decide(t, lag)).collect(),
    }
}
