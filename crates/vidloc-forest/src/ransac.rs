//! Preemptive RANSAC over scene-coordinate predictions (Shotton et al. 2013, §3.2; Nistér 2005).
//!
//! Each observed pixel gives a camera-space point (from its depth) and a few candidate world
//! points (the leaf modes of every tree). A hypothesis is the Kabsch fit of three such pairs;
//! all hypotheses are scored on a fresh batch of pixels each round (a pixel is an inlier when
//! some candidate lies within the inlier threshold of the transformed camera point), the worse
//! half is dropped and the survivors are refitted on the inliers they collected. The last one is
//! refined on the inliers among all pixels until its inlier set stops changing. A frame whose
//! best pose has too few inliers, or whose samples never give a usable hypothesis, has no
//! estimate: SCoRe forests fail this way, and the failure is reported rather than hidden.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vidloc_geometry::{CamToWorld, Pose, Vec3};

use crate::kabsch::{kabsch, kabsch_weighted};

pub mod alternatives;
mod batch;
pub use alternatives::{HypothesesConfig, RansacHypotheses};
use batch::Batch;

/// Parameters of preemptive RANSAC.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RansacConfig {
    /// Number of initial hypotheses.
    pub hypotheses: usize,
    /// Pixels scored per round.
    pub batch_size: usize,
    /// A pixel is an inlier of a pose when a candidate lies within this distance (metres) of its
    /// transformed camera point…
    pub inlier_threshold_m: f64,
    /// … or within this many of the pixel's footprints (metres per pixel at its depth, `depth /
    /// focal`), when that is larger: a leaf cannot resolve the scene finer than the pixels it
    /// learnt from, so at low resolution or far away a fixed metric threshold would reject right
    /// predictions.
    pub inlier_threshold_px: f64,
    /// A final pose with fewer inliers than this is rejected (no estimate for the frame).
    pub min_inliers: usize,
    /// A final pose explaining less than this share of the observations is rejected too: a
    /// wrong pose still collects a few chance inliers, a right one a sizeable share.
    pub min_inlier_fraction: f64,
    /// Maximum refinement iterations of the surviving hypothesis.
    pub refine_iterations: usize,
    /// Tries at drawing a non-degenerate triple before a hypothesis slot is given up.
    pub max_sample_attempts: usize,
    /// The three camera points of a hypothesis must be at least this far apart (metres).
    pub min_sample_separation_m: f64,
    /// Pairwise distances of the three camera points and of their world points must agree
    /// within this tolerance (metres): a rigid motion preserves distances.
    pub rigidity_tolerance_m: f64,
}

impl Default for RansacConfig {
    fn default() -> Self {
        RansacConfig {
            hypotheses: 1024,
            batch_size: 500,
            inlier_threshold_m: 0.1,
            inlier_threshold_px: 0.0,
            min_inliers: 30,
            min_inlier_fraction: 0.1,
            refine_iterations: 10,
            max_sample_attempts: 100,
            min_sample_separation_m: 0.05,
            rigidity_tolerance_m: 0.1,
        }
    }
}

/// Pixels with their camera-space point and candidate world points, stored flat.
#[derive(Debug, Clone, Default)]
pub struct Observations {
    cam: Vec<Vec3>,
    /// Metres per pixel at each pixel's depth (0 when unknown).
    footprint: Vec<f64>,
    /// `offsets[i]..offsets[i + 1]` indexes the candidates of pixel `i`.
    offsets: Vec<u32>,
    world: Vec<Vec3>,
    weights: Vec<f32>,
}

impl Observations {
    /// No observations.
    pub fn new() -> Observations {
        Observations {
            offsets: vec![0],
            ..Default::default()
        }
    }

    /// Add a pixel: its camera-space point and its `(world point, weight)` candidates. A pixel
    /// without candidates or with only non-positive weights is still scored (it can never be an
    /// inlier) but is never drawn for a hypothesis.
    pub fn push(&mut self, cam: Vec3, candidates: impl IntoIterator<Item = (Vec3, f32)>) {
        self.push_pixel(cam, 0.0, candidates);
    }

    /// [`Observations::push`] for a pixel whose footprint at its depth is `footprint_m` metres
    /// (depth / focal length), which [`RansacConfig::inlier_threshold_px`] scales.
    pub fn push_pixel(
        &mut self,
        cam: Vec3,
        footprint_m: f64,
        candidates: impl IntoIterator<Item = (Vec3, f32)>,
    ) {
        for (w, weight) in candidates {
            self.world.push(w);
            self.weights.push(weight);
        }
        self.cam.push(cam);
        self.footprint.push(footprint_m);
        self.offsets.push(self.world.len() as u32);
    }

    /// Squared inlier threshold of every pixel under `config`.
    fn thresholds_sq(&self, config: &RansacConfig) -> Vec<f64> {
        self.footprint
            .iter()
            .map(|f| {
                config
                    .inlier_threshold_m
                    .max(config.inlier_threshold_px * f)
                    .powi(2)
            })
            .collect()
    }

    /// Number of pixels.
    pub fn len(&self) -> usize {
        self.cam.len()
    }

    /// Whether there are no pixels.
    pub fn is_empty(&self) -> bool {
        self.cam.is_empty()
    }

    /// Number of pixels that are inliers of `pose` (camera-to-world) under the thresholds of
    /// `config`: a diagnostic, e.g. how many pixels the ground-truth pose would explain.
    pub fn count_inliers(&self, pose: &Pose, config: &RansacConfig) -> usize {
        all_inliers(self, pose, &self.thresholds_sq(config)).len()
    }

    fn candidates(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i] as usize..self.offsets[i + 1] as usize
    }

    /// The candidate of pixel `i` closest to `p`, when within `threshold²`.
    fn best_match(&self, i: usize, p: Vec3, threshold_sq: f64) -> Option<usize> {
        let range = self.candidates(i);
        nearest_within(&self.world[range.clone()], p, threshold_sq).map(|k| range.start + k)
    }

    /// A candidate of pixel `i` drawn with probability proportional to its weight.
    fn draw_candidate(&self, i: usize, rng: &mut ChaCha8Rng) -> Option<usize> {
        let range = self.candidates(i);
        let total: f32 = self.weights[range.clone()].iter().filter(|w| **w > 0.0).sum();
        if total <= 0.0 {
            return None;
        }
        let mut x = rng.random::<f32>() * total;
        for c in range.clone() {
            let w = self.weights[c].max(0.0);
            if x < w {
                return Some(c);
            }
            x -= w;
        }
        range.rev().find(|&c| self.weights[c] > 0.0)
    }
}

/// Why a frame got no pose.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoPose {
    /// Too few pixels with depth and a prediction to fit and verify a pose.
    #[error("only {have} usable pixels, need at least {need}")]
    TooFewObservations { have: usize, need: usize },
    /// Every sampled triple was degenerate or violated rigidity.
    #[error("no non-degenerate hypothesis in {attempts} sampling attempts")]
    NoHypothesis { attempts: usize },
    /// The best pose explains too few pixels.
    #[error("best pose has {found} inliers, need at least {need}")]
    TooFewInliers { found: usize, need: usize },
}

/// The accepted pose of a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacPose {
    /// Camera-to-world pose.
    pub pose: CamToWorld,
    /// Inliers among all observations under `pose`.
    pub inliers: usize,
    /// Number of observations.
    pub observations: usize,
}

struct Hypothesis {
    pose: Pose,
    outliers: usize,
    /// `(pixel, candidate)` inlier pairs collected while scoring.
    inliers: Vec<(u32, u32)>,
}

/// Estimate the camera-to-world pose from the observations (see the module docs).
pub fn preemptive_ransac(
    obs: &Observations,
    config: &RansacConfig,
    rng: &mut ChaCha8Rng,
) -> Result<RansacPose, NoPose> {
    search(obs, config, rng, None).map(|(pose, _)| pose)
}

/// [`preemptive_ransac`] keeping, besides its pose, the best distinct runners-up and the poses
/// `priors` (e.g. the previous frame's hypotheses) refine to (see [`alternatives`]): the same
/// draws, so `best` is the plain search's outcome, bit for bit.
pub fn preemptive_ransac_hypotheses(
    obs: &Observations,
    config: &RansacConfig,
    keep: &HypothesesConfig,
    priors: &[Pose],
    rng: &mut ChaCha8Rng,
) -> RansacHypotheses {
    let (best, alternatives) = match search(obs, config, rng, Some(keep)) {
        Ok((best, alternatives)) => (Ok(best), alternatives),
        Err(e) => (Err(e), Vec::new()),
    };
    let tracked = if priors.is_empty() || obs.len() < config.min_inliers.max(3) {
        Vec::new()
    } else {
        let existing: Vec<Pose> = best.iter().chain(&alternatives).map(|p| p.pose.0).collect();
        track(obs, config, keep, priors, &existing)
    };
    RansacHypotheses {
        best,
        alternatives,
        tracked,
    }
}

/// `pose` refitted on its inliers among `obs` as RANSAC's winner is, then on them weighted by
/// their residuals ([`refine_robust`]), when the refitted pose is accepted: the temporal model's
/// chosen pose refined on more pixels than RANSAC drew. The weighted refit (the demo's aliased
/// scene, held-out walks 13–16 of seeds 0 and 1, a forest on walks 1–12): 59.7 / 69.7 → 65.5 /
/// 75.8 % within 5 cm / 5°, median 3.5 / 2.7 → 2.8 / 1.9 cm.
pub fn refine_pose(obs: &Observations, config: &RansacConfig, pose: &Pose) -> Option<RansacPose> {
    if obs.len() < config.min_inliers.max(3) {
        return None;
    }
    let threshold_sq = obs.thresholds_sq(config);
    let (pose, _) = refine(obs, *pose, &threshold_sq, config.refine_iterations);
    let pose = refine_robust(obs, pose, &threshold_sq, ROBUST_ITERATIONS);
    let inliers = all_inliers(obs, &pose, &threshold_sq).len();
    (inliers >= acceptance(config, obs.len())).then(|| accepted(pose, inliers, obs.len()))
}

/// Refits of [`refine_robust`].
const ROBUST_ITERATIONS: usize = 5;

/// `pose` refitted `iterations` times on its inliers weighted by Tukey's biweight of their
/// residual, `(1 − r²/τ²)²` for a residual `r` under the pixel's inlier threshold `τ`: the plain
/// refit weighs a pair at the threshold as much as one that fits exactly, and at low resolution
/// the leaves' wrong modes that happen to lie within the threshold pull the pose by centimetres.
fn refine_robust(obs: &Observations, mut pose: Pose, threshold_sq: &[f64], iterations: usize) -> Pose {
    for _ in 0..iterations {
        let rigid = Rigid::of(&pose);
        let (mut cam, mut world, mut weights) = (Vec::new(), Vec::new(), Vec::new());
        for (i, &t2) in threshold_sq.iter().enumerate() {
            let p = rigid.apply(obs.cam[i]);
            if let Some(c) = obs.best_match(i, p, t2) {
                let w = obs.world[c];
                cam.push(obs.cam[i]);
                world.push(w);
                weights.push((1.0 - dist_sq(w, p) / t2).powi(2));
            }
        }
        match kabsch_weighted(&cam, &world, &weights) {
            Some(p) => pose = p,
            None => break,
        }
    }
    pose
}

/// Inlier thresholds of the coarse passes of [`track`], as multiples of the configured one.
const TRACK_SCALES: [f64; 2] = [4.0, 2.0];

/// The accepted poses distinct from `existing` that `priors` refine to: refined first with
/// inlier thresholds [`TRACK_SCALES`] times the configured one (a prior from the previous frame
/// is off by the camera's motion), then as the winner is.
fn track(
    obs: &Observations,
    config: &RansacConfig,
    keep: &HypothesesConfig,
    priors: &[Pose],
    existing: &[Pose],
) -> Vec<RansacPose> {
    let threshold_sq = obs.thresholds_sq(config);
    let coarse: Vec<Vec<f64>> = TRACK_SCALES
        .iter()
        .map(|s| threshold_sq.iter().map(|t| t * s * s).collect())
        .collect();
    let need = acceptance(config, obs.len());
    alternatives::select(existing, priors.iter().copied(), keep.count, keep, |mut pose| {
        for thresholds in &coarse {
            pose = refine(obs, pose, thresholds, config.refine_iterations).0;
        }
        let (pose, inliers) = refine(obs, pose, &threshold_sq, config.refine_iterations);
        (inliers.len() >= need).then(|| accepted(pose, inliers.len(), obs.len()))
    })
}

/// Fewest inliers of an accepted pose among `observations` pixels.
fn acceptance(config: &RansacConfig, observations: usize) -> usize {
    config
        .min_inliers
        .max(3)
        .max((config.min_inlier_fraction * observations as f64).ceil() as usize)
}

/// The preemptive search; with `keep`, the hypotheses dropped once at most
/// [`HypothesesConfig::pool`] are left are kept for [`alternatives::select`].
fn search(
    obs: &Observations,
    config: &RansacConfig,
    rng: &mut ChaCha8Rng,
    keep: Option<&HypothesesConfig>,
) -> Result<(RansacPose, Vec<RansacPose>), NoPose> {
    let need = config.min_inliers.max(3);
    if obs.len() < need {
        return Err(NoPose::TooFewObservations {
            have: obs.len(),
            need,
        });
    }
    let mut hyps = sample_hypotheses(obs, config, rng);
    if hyps.is_empty() {
        return Err(NoPose::NoHypothesis {
            attempts: config.hypotheses * config.max_sample_attempts,
        });
    }
    let threshold_sq = obs.thresholds_sq(config);
    let batch_size = config.batch_size.clamp(1, obs.len());
    // Rounds' dropped hypotheses, best first within a round (only with `keep`).
    let mut dropped: Vec<Vec<Hypothesis>> = Vec::new();
    while hyps.len() > 1 {
        let pixels: Vec<usize> = (0..batch_size).map(|_| rng.random_range(0..obs.len())).collect();
        let batch = Batch::gather(obs, &pixels, &threshold_sq);
        hyps.par_iter_mut().for_each(|h| {
            h.outliers += batch.score(&Rigid::of(&h.pose), &mut h.inliers);
        });
        // Stable sort: ties keep sampling order, so the outcome depends only on the seed.
        hyps.sort_by_key(|h| h.outliers);
        let survivors = hyps.len().div_ceil(2);
        match keep {
            Some(k) if hyps.len() <= k.pool() => dropped.push(hyps.split_off(survivors)),
            _ => hyps.truncate(survivors),
        }
        hyps.par_iter_mut().for_each(|h| {
            if let Some(p) = fit_pairs(obs, h.inliers.iter().map(|&(i, c)| (i as usize, c as usize))) {
                h.pose = p;
            }
        });
    }
    let need = acceptance(config, obs.len());
    let best = refine(obs, hyps[0].pose, &threshold_sq, config.refine_iterations);
    let alternatives = match keep {
        Some(k) => {
            let pool = dropped.iter().rev().flatten().map(|h| h.pose);
            let want = k.count.saturating_sub(1);
            alternatives::select(&[best.0], pool, want, k, |pose| {
                let (pose, inliers) = refine(obs, pose, &threshold_sq, config.refine_iterations);
                (inliers.len() >= need).then(|| accepted(pose, inliers.len(), obs.len()))
            })
        }
        None => Vec::new(),
    };
    let (pose, inliers) = best;
    if inliers.len() < need {
        return Err(NoPose::TooFewInliers {
            found: inliers.len(),
            need,
        });
    }
    Ok((accepted(pose, inliers.len(), obs.len()), alternatives))
}

fn accepted(pose: Pose, inliers: usize, observations: usize) -> RansacPose {
    RansacPose {
        pose: CamToWorld(pose.canonical()),
        inliers,
        observations,
    }
}

/// Refit `pose` on the inliers among all pixels until its inlier set stops changing (or stops
/// growing, or `iterations` refits).
fn refine(
    obs: &Observations,
    mut pose: Pose,
    threshold_sq: &[f64],
    iterations: usize,
) -> (Pose, Vec<(usize, usize)>) {
    let mut inliers = all_inliers(obs, &pose, threshold_sq);
    for _ in 0..iterations {
        let Some(refined) = fit_pairs(obs, inliers.iter().copied()) else {
            break;
        };
        let next = all_inliers(obs, &refined, threshold_sq);
        if next.len() < inliers.len() {
            break;
        }
        let converged = next == inliers;
        pose = refined;
        inliers = next;
        if converged {
            break;
        }
    }
    (pose, inliers)
}

/// Index of the point of `points` closest to `p` (the first of equals), when its squared distance
/// is below `threshold_sq`.
#[inline]
fn nearest_within(points: &[Vec3], p: Vec3, threshold_sq: f64) -> Option<usize> {
    let mut best = None;
    let mut best_d = threshold_sq;
    for (k, w) in points.iter().enumerate() {
        let d = dist_sq(*w, p);
        if d < best_d {
            best_d = d;
            best = Some(k);
        }
    }
    best
}

fn sample_hypotheses(obs: &Observations, config: &RansacConfig, rng: &mut ChaCha8Rng) -> Vec<Hypothesis> {
    let mut hyps = Vec::with_capacity(config.hypotheses);
    for _ in 0..config.hypotheses {
        for _ in 0..config.max_sample_attempts {
            if let Some(pose) = sample_one(obs, config, rng) {
                hyps.push(Hypothesis {
                    pose,
                    outliers: 0,
                    inliers: Vec::new(),
                });
                break;
            }
        }
    }
    hyps
}

/// One hypothesis from three random pixels, or `None` when the draw is degenerate.
///
/// The first pixel's world point is one of its candidates drawn by weight; the second and third
/// pixels take, among all their candidates, the one whose distances to the points chosen before
/// best match the camera-space distances (a rigid motion preserves them). A pixel with several
/// modes (one per tree, several per leaf) thus contributes its consistent one, instead of a
/// random one that is wrong most of the time.
fn sample_one(obs: &Observations, config: &RansacConfig, rng: &mut ChaCha8Rng) -> Option<Pose> {
    let n = obs.len();
    let idx = [
        rng.random_range(0..n),
        rng.random_range(0..n),
        rng.random_range(0..n),
    ];
    if idx[0] == idx[1] || idx[0] == idx[2] || idx[1] == idx[2] {
        return None;
    }
    let cam = idx.map(|i| obs.cam[i]);
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        if dist(cam[a], cam[b]) < config.min_sample_separation_m {
            return None;
        }
    }
    let mut world = [[0.0; 3]; 3];
    world[0] = obs.world[obs.draw_candidate(idx[0], rng)?];
    for k in 1..3 {
        let mut best: Option<(f64, Vec3)> = None;
        for c in obs.candidates(idx[k]) {
            if obs.weights[c] <= 0.0 {
                continue;
            }
            let w = obs.world[c];
            // Worst rigidity violation against the points chosen so far.
            let worst = (0..k)
                .map(|j| (dist(cam[k], cam[j]) - dist(w, world[j])).abs())
                .fold(0.0, f64::max);
            if worst <= config.rigidity_tolerance_m && best.is_none_or(|(b, _)| worst < b) {
                best = Some((worst, w));
            }
        }
        world[k] = best?.1;
    }
    kabsch(&cam, &world)
}

fn fit_pairs(obs: &Observations, pairs: impl Iterator<Item = (usize, usize)>) -> Option<Pose> {
    let (cam, world): (Vec<Vec3>, Vec<Vec3>) = pairs.map(|(i, c)| (obs.cam[i], obs.world[c])).unzip();
    kabsch(&cam, &world)
}

fn all_inliers(obs: &Observations, pose: &Pose, threshold_sq: &[f64]) -> Vec<(usize, usize)> {
    let pose = Rigid::of(pose);
    (0..obs.len())
        .filter_map(|i| {
            obs.best_match(i, pose.apply(obs.cam[i]), threshold_sq[i])
                .map(|c| (i, c))
        })
        .collect()
}

/// A pose as its rotation matrix and translation, for transforming many points:
/// [`Pose::transform_point`] rebuilds the matrix from the quaternion for every point (13 % of
/// localization time in `perf`). The arithmetic is the same, so are the results.
struct Rigid {
    r: [[f64; 3]; 3],
    t: Vec3,
}

impl Rigid {
    fn of(pose: &Pose) -> Rigid {
        Rigid {
            r: pose.rotation.to_matrix(),
            t: pose.translation,
        }
    }

    /// `R·p + t`, as [`Pose::transform_point`] computes it.
    #[inline]
    fn apply(&self, p: Vec3) -> Vec3 {
        let m = &self.r;
        [
            (m[0][0] * p[0] + m[0][1] * p[1] + m[0][2] * p[2]) + self.t[0],
            (m[1][0] * p[0] + m[1][1] * p[1] + m[1][2] * p[2]) + self.t[1],
            (m[2][0] * p[0] + m[2][1] * p[1] + m[2][2] * p[2]) + self.t[2],
        ]
    }
}

fn dist(a: Vec3, b: Vec3) -> f64 {
    dist_sq(a, b).sqrt()
}

#[inline]
fn dist_sq(a: Vec3, b: Vec3) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use vidloc_geometry::{Quat, frame_error};

    fn truth() -> Pose {
        Pose::new(
            Quat::from_axis_angle([0.2, 1.0, -0.3], 0.8).unwrap(),
            [0.7, -1.2, 2.0],
        )
    }

    fn cam_point(rng: &mut ChaCha8Rng) -> Vec3 {
        let z = rng.random_range(0.8..4.0);
        [
            rng.random_range(-0.6..0.6) * z,
            rng.random_range(-0.45..0.45) * z,
            z,
        ]
    }

    /// `n` pixels; a fraction `outlier_frac` of them have only wrong candidates, the others one
    /// correct candidate (with 1 cm noise) among `extra` wrong ones.
    fn scene(n: usize, outlier_frac: f64, extra: usize, seed: u64) -> Observations {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let t = truth();
        let mut obs = Observations::new();
        for i in 0..n {
            let c = cam_point(&mut rng);
            let mut cands: Vec<(Vec3, f32)> = (0..extra)
                .map(|_| {
                    let w = [
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-3.0..3.0),
                        rng.random_range(-1.0..4.0),
                    ];
                    (w, rng.random_range(0.1..1.0))
                })
                .collect();
            if (i as f64) >= outlier_frac * n as f64 {
                let w = t.transform_point(c);
                let noisy = std::array::from_fn(|k| w[k] + rng.random_range(-0.01..0.01));
                cands.push((noisy, rng.random_range(0.1..1.0)));
            } else if extra == 0 {
                let w = [
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-3.0..3.0),
                    rng.random_range(-1.0..4.0),
                ];
                cands.push((w, 1.0));
            }
            obs.push(c, cands);
        }
        obs
    }

    #[test]
    fn recovers_pose_with_half_the_pixels_outliers() {
        let obs = scene(1000, 0.5, 0, 3);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let out = preemptive_ransac(&obs, &RansacConfig::default(), &mut rng).expect("pose");
        let err = frame_error(&out.pose, &CamToWorld(truth()));
        assert!(err.translation_m < 0.01 && err.rotation_deg < 0.5, "{err:?}");
        assert!((450..=550).contains(&out.inliers), "inliers {}", out.inliers);
    }

    #[test]
    fn recovers_pose_with_wrong_modes_mixed_in() {
        // Every pixel has two wrong candidates besides the right one, and 40 % have no right one.
        let obs = scene(1500, 0.4, 2, 8);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let out = preemptive_ransac(&obs, &RansacConfig::default(), &mut rng).expect("pose");
        let err = frame_error(&out.pose, &CamToWorld(truth()));
        assert!(err.translation_m < 0.01 && err.rotation_deg < 0.5, "{err:?}");
    }

    #[test]
    fn inlier_threshold_grows_with_the_pixel_footprint() {
        // Right candidates off by up to 0.15 m per axis (a coarse forest), the metric threshold
        // 5 cm: the pose is missed. With footprints of 5 cm and a 6-footprint threshold (0.3 m)
        // it is found to a few centimetres (the refit averages the noise).
        let t = truth();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let mut obs = Observations::new();
        for _ in 0..1500 {
            let c = cam_point(&mut rng);
            let w = t.transform_point(c);
            let noisy = std::array::from_fn(|k| w[k] + rng.random_range(-0.15..0.15));
            obs.push_pixel(c, 0.05, [(noisy, 1.0)]);
        }
        let strict = RansacConfig {
            inlier_threshold_m: 0.05,
            rigidity_tolerance_m: 0.6,
            ..RansacConfig::default()
        };
        let missed = preemptive_ransac(&obs, &strict, &mut ChaCha8Rng::seed_from_u64(1));
        assert!(missed.is_err(), "{missed:?}");
        let scaled = RansacConfig {
            inlier_threshold_px: 6.0,
            ..strict
        };
        let out = preemptive_ransac(&obs, &scaled, &mut ChaCha8Rng::seed_from_u64(1)).expect("pose");
        let err = frame_error(&out.pose, &CamToWorld(truth()));
        assert!(err.translation_m < 0.05 && err.rotation_deg < 2.0, "{err:?}");
        assert_eq!(obs.count_inliers(&t, &scaled), obs.len());
    }

    #[test]
    fn rigid_transforms_points_exactly_as_the_pose_does() {
        let t = truth();
        let rigid = Rigid::of(&t);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..100 {
            let p = cam_point(&mut rng);
            assert_eq!(rigid.apply(p), t.transform_point(p));
        }
    }

    #[test]
    fn same_seed_same_pose() {
        let obs = scene(600, 0.5, 1, 4);
        let cfg = RansacConfig {
            hypotheses: 128,
            ..RansacConfig::default()
        };
        let a = preemptive_ransac(&obs, &cfg, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        let b = preemptive_ransac(&obs, &cfg, &mut ChaCha8Rng::seed_from_u64(1)).unwrap();
        assert_eq!(a, b);
    }

    /// Every pixel predicts its world point and the same point in a twin room 8.5 m along x.
    fn twin_scene(n: usize, seed: u64) -> Observations {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let t = truth();
        let mut obs = Observations::new();
        for _ in 0..n {
            let c = cam_point(&mut rng);
            let w = t.transform_point(c);
            let twin = [w[0] + 8.5, w[1], w[2]];
            obs.push(c, [(w, 1.0), (twin, 1.0)]);
        }
        obs
    }

    fn twin_of(p: &Pose) -> Pose {
        Pose::new(
            p.rotation,
            [p.translation[0] + 8.5, p.translation[1], p.translation[2]],
        )
    }

    #[test]
    fn keeps_the_twin_as_a_distinct_runner_up_and_the_winner_unchanged() {
        let obs = twin_scene(600, 21);
        let cfg = RansacConfig::default();
        let keep = HypothesesConfig::default();
        let plain = preemptive_ransac(&obs, &cfg, &mut ChaCha8Rng::seed_from_u64(4)).unwrap();
        let all = preemptive_ransac_hypotheses(&obs, &cfg, &keep, &[], &mut ChaCha8Rng::seed_from_u64(4));
        assert_eq!(all.best, Ok(plain), "the winner is the plain search's");
        assert!(all.tracked.is_empty());
        let accepted: Vec<&RansacPose> = all.accepted().collect();
        assert!(accepted.len() <= keep.count);
        for (i, a) in accepted.iter().enumerate() {
            for b in &accepted[i + 1..] {
                assert!(keep.distinct(&a.pose.0, &b.pose.0), "{a:?} and {b:?} are one");
            }
        }
        // Both rooms are among the hypotheses, each to the centimetre.
        for room in [truth(), twin_of(&truth())] {
            let found = accepted
                .iter()
                .any(|h| frame_error(&h.pose, &CamToWorld(room)).translation_m < 0.01);
            assert!(
                found,
                "no hypothesis in the room at {:?}: {accepted:?}",
                room.translation
            );
        }
    }

    #[test]
    fn a_prior_from_the_previous_frame_is_tracked_into_its_room() {
        // Only the winner is kept (count 1): the other room comes from the prior, off by the
        // camera's motion (8 cm, 6°), refined to the centimetre.
        let obs = twin_scene(600, 22);
        let cfg = RansacConfig::default();
        let keep = HypothesesConfig {
            count: 1,
            ..HypothesesConfig::default()
        };
        let plain = preemptive_ransac(&obs, &cfg, &mut ChaCha8Rng::seed_from_u64(5)).unwrap();
        let near_truth = frame_error(&plain.pose, &CamToWorld(truth())).translation_m < 0.01;
        let other = if near_truth { twin_of(&truth()) } else { truth() };
        let turn = Quat::from_axis_angle([0.0, 0.0, 1.0], 6f64.to_radians()).unwrap();
        let prior = Pose::new(
            turn * other.rotation,
            [
                other.translation[0] + 0.05,
                other.translation[1] - 0.06,
                other.translation[2],
            ],
        );
        let all = preemptive_ransac_hypotheses(
            &obs,
            &cfg,
            &keep,
            &[prior, plain.pose.0],
            &mut ChaCha8Rng::seed_from_u64(5),
        );
        assert_eq!(all.best, Ok(plain));
        assert!(all.alternatives.is_empty());
        assert_eq!(
            all.tracked.len(),
            1,
            "the prior on the winner is not kept twice: {all:?}"
        );
        let err = frame_error(&all.tracked[0].pose, &CamToWorld(other));
        assert!(err.translation_m < 0.01 && err.rotation_deg < 0.5, "{err:?}");
    }

    #[test]
    fn pure_noise_gives_no_estimate() {
        let obs = scene(800, 1.0, 0, 6);
        let cfg = RansacConfig {
            min_inliers: 50,
            ..RansacConfig::default()
        };
        let err = preemptive_ransac(&obs, &cfg, &mut ChaCha8Rng::seed_from_u64(2)).unwrap_err();
        assert!(
            matches!(err, NoPose::TooFewInliers { .. } | NoPose::NoHypothesis { .. }),
            "{err:?}"
        );
    }

    #[test]
    fn too_few_pixels_and_degenerate_pixels_give_no_estimate() {
        let obs = scene(10, 0.0, 0, 1);
        let err = preemptive_ransac(&obs, &RansacConfig::default(), &mut ChaCha8Rng::seed_from_u64(2));
        assert_eq!(err, Err(NoPose::TooFewObservations { have: 10, need: 30 }));
        // All camera points on one spot: every triple is degenerate.
        let mut same = Observations::new();
        for _ in 0..100 {
            same.push([0.0, 0.0, 1.0], [([1.0, 1.0, 1.0], 1.0)]);
        }
        let err = preemptive_ransac(&same, &RansacConfig::default(), &mut ChaCha8Rng::seed_from_u64(2));
        assert!(matches!(err, Err(NoPose::NoHypothesis { .. })), "{err:?}");
    }
}
