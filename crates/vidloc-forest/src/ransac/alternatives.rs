//! A frame's best distinct pose hypotheses, not only the winner.
//!
//! Why: in a scene with identical rooms a frame inside one of them is explained equally well
//! by a pose in either twin, and preemptive RANSAC keeps whichever survives its last round:
//! the wrong twin about half the time. The runner-up twin was among the last rounds'
//! survivors; a temporal model over the frames of a sequence ([`crate::temporal`]) can pick
//! it when the trajectory says so, if RANSAC hands it over.
//!
//! The hypotheses dropped once at most [`HypothesesConfig::pool`] are left (they have been
//! scored on the most pixels) are visited from the last round back, best first within a
//! round; each one farther than [`HypothesesConfig::min_translation_m`] or
//! [`HypothesesConfig::min_rotation_deg`] from every pose kept so far is refined on all pixels
//! as the winner is, and kept when it passes the same acceptance test and is still distinct
//! after refining. Nothing here draws random numbers, so the winner is the plain search's.
//!
//! RANSAC's own pool often lacks the right twin (its leaf modes favour one room, and many
//! wrong poses score alike at low resolution), although the right pose explains as many pixels:
//! so a frame of a sequence also refines the previous frame's hypotheses on its own pixels
//! (coarse to fine, the camera having moved since) and keeps those it accepts, the same way.

use vidloc_geometry::{Pose, rotation_error_deg, translation_error};

use super::RansacPose;
use crate::NoPose;

/// How many distinct hypotheses a frame keeps, and what distinct means.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HypothesesConfig {
    /// Hypotheses kept per frame, the winner included (at least 1).
    pub count: usize,
    /// Two poses are distinct when their positions are farther apart than this (metres) …
    pub min_translation_m: f64,
    /// … or their orientations differ by more than this (degrees).
    pub min_rotation_deg: f64,
}

impl Default for HypothesesConfig {
    fn default() -> Self {
        HypothesesConfig {
            count: 8,
            min_translation_m: 0.3,
            min_rotation_deg: 15.0,
        }
    }
}

impl HypothesesConfig {
    /// Hypotheses dropped once at most this many are left are candidates: four per kept one.
    pub fn pool(&self) -> usize {
        4 * self.count.max(1)
    }

    /// Whether `a` and `b` are farther apart than the distinct-hypothesis distances.
    pub fn distinct(&self, a: &Pose, b: &Pose) -> bool {
        translation_error(a.translation, b.translation) > self.min_translation_m
            || rotation_error_deg(a.rotation, b.rotation) > self.min_rotation_deg
    }
}

/// A frame's outcome with its runners-up.
#[derive(Debug, Clone, PartialEq)]
pub struct RansacHypotheses {
    /// The plain search's outcome ([`super::preemptive_ransac`]).
    pub best: Result<RansacPose, NoPose>,
    /// Accepted hypotheses distinct from `best` (even a rejected one) and from each other, in
    /// the order found (the later RANSAC dropped them, the earlier); at most `count − 1`.
    pub alternatives: Vec<RansacPose>,
    /// Accepted poses tracked from the previous frame's hypotheses (see [`super::track`]),
    /// distinct from all the others; at most `count`.
    pub tracked: Vec<RansacPose>,
}

impl RansacHypotheses {
    /// Every accepted hypothesis: the winner (if accepted) first, then the alternatives, then
    /// the tracked ones.
    pub fn accepted(&self) -> impl Iterator<Item = &RansacPose> {
        self.best.iter().chain(&self.alternatives).chain(&self.tracked)
    }
}

/// Up to `want` hypotheses of `pool` (best first) distinct from `existing` and from each other,
/// each refined and accepted by `refine` (`None`: rejected).
pub(super) fn select(
    existing: &[Pose],
    pool: impl Iterator<Item = Pose>,
    want: usize,
    config: &HypothesesConfig,
    mut refine: impl FnMut(Pose) -> Option<RansacPose>,
) -> Vec<RansacPose> {
    let mut kept: Vec<RansacPose> = Vec::with_capacity(want);
    let far = |p: &Pose, kept: &[RansacPose]| {
        existing.iter().all(|e| config.distinct(p, e)) && kept.iter().all(|k| config.distinct(p, &k.pose.0))
    };
    for pose in pool {
        if kept.len() >= want {
            break;
        }
        if !far(&pose, &kept) {
            continue;
        }
        if let Some(r) = refine(pose)
            && far(&r.pose.0, &kept)
        {
            kept.push(r);
        }
    }
    kept
}
