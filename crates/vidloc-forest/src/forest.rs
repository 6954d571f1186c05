//! The forest: training trees on random pixel subsets of training frames, and localizing a frame
//! with their predictions and preemptive RANSAC.
//!
//! Each tree sees its own random subset of frames (`frames_per_tree`) and of pixels with depth
//! in each (`pixels_per_frame`), labelled with their scene coordinate: the world position of the
//! pixel, `pose ∘ backproject(u, v, depth)`. Trees are trained one after another, each in
//! parallel inside, so at most one tree's frames are in memory.

use std::borrow::Cow;
use std::time::Instant;

use indicatif::ProgressBar;
use rand::seq::index::sample;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use vidloc_geometry::{CamToWorld, Pose};

use crate::ForestError;
use crate::image::{DepthCamera, RgbdImage};
use crate::ransac::{
    HypothesesConfig, NoPose, Observations, RansacConfig, RansacHypotheses, RansacPose, preemptive_ransac,
    preemptive_ransac_hypotheses, refine_pose,
};
use crate::refill::refill_leaves;
use crate::seed::{derived_rng, derived_seed};
use crate::temporal::MotionPrior;
use crate::train::{Sample, TreeConfig, grow_tree};
use crate::tree::Tree;

/// How a forest is trained.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ForestConfig {
    /// Number of trees.
    pub trees: usize,
    /// Frames drawn (without replacement) for each tree; all frames when there are fewer.
    pub frames_per_tree: usize,
    /// Pixels with depth drawn from each of those frames to grow the splits; all when there are
    /// fewer.
    pub pixels_per_frame: usize,
    /// Pixels with depth drawn from each of the tree's frames and pushed down the grown tree to
    /// find its leaf modes (Shotton et al.'s leaf refill, [`crate::refill`]); all when there are
    /// fewer. 0: the leaves keep the modes of the pixels the splits were grown on.
    pub refill_pixels_per_frame: usize,
    /// Frames (drawn without replacement from all training frames, all when there are fewer)
    /// whose pixels refill each tree's leaves; 0: the tree's own `frames_per_tree` frames. Frames
    /// outside the tree's own are decoded in chunks while refilling, so memory stays one tree's
    /// frames.
    #[serde(default)]
    pub refill_frames: usize,
    /// How each tree grows.
    pub tree: TreeConfig,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Default for ForestConfig {
    /// The relocforests defaults (5 trees of depth 16, 500 frames per tree, 5000 pixels per
    /// frame), and leaves refilled with 20 000 pixels per frame (every pixel up to 160×120).
    fn default() -> Self {
        ForestConfig {
            trees: 5,
            frames_per_tree: 500,
            pixels_per_frame: 5000,
            refill_pixels_per_frame: 20_000,
            refill_frames: 0,
            tree: TreeConfig::default(),
            seed: 0,
        }
    }
}

impl ForestConfig {
    fn validate(&self) -> Result<(), ForestError> {
        let bad = |m: &str| Err(ForestError::InvalidConfig(m.to_string()));
        if self.trees == 0 {
            return bad("trees must be at least 1");
        }
        if self.trees > u32::MAX as usize {
            return bad("too many trees");
        }
        if self.frames_per_tree == 0 || self.pixels_per_frame == 0 {
            return bad("frames per tree and pixels per frame must be at least 1");
        }
        if self.tree.features_per_node == 0 {
            return bad("features per node must be at least 1");
        }
        if !(self.tree.max_offset_m.is_finite() && self.tree.max_offset_m > 0.0) {
            return bad("max offset must be a positive number of metres");
        }
        if !(self.tree.mean_shift.bandwidth_m.is_finite() && self.tree.mean_shift.bandwidth_m > 0.0) {
            return bad("mean-shift bandwidth must be a positive number of metres");
        }
        if self.tree.mean_shift.max_modes == 0 || self.tree.mean_shift.max_modes > u8::MAX as usize {
            return bad("modes per leaf must be in 1..=255");
        }
        Ok(())
    }
}

/// A training frame: decoded image and camera-to-world ground truth.
#[derive(Debug, Clone)]
pub struct TrainingFrame {
    /// Depth and colour.
    pub image: RgbdImage,
    /// Camera-to-world pose.
    pub pose: CamToWorld,
}

/// Where training frames come from: in memory, or decoded from disk on demand.
pub trait FrameSource: Sync {
    /// Number of frames.
    fn len(&self) -> usize;
    /// Whether there are none.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Decode frame `i`.
    fn load(&self, i: usize) -> Result<TrainingFrame, ForestError>;
}

impl FrameSource for [TrainingFrame] {
    fn len(&self) -> usize {
        <[TrainingFrame]>::len(self)
    }
    fn load(&self, i: usize) -> Result<TrainingFrame, ForestError> {
        Ok(self[i].clone())
    }
}

/// What is known about how a forest was made.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrainingInfo {
    /// Depth camera of the training frames.
    pub camera: DepthCamera,
    /// Width and height of the training frames (pixels), which `camera` describes; `None` in
    /// models of format version 1, which did not record it.
    pub image_size: Option<(u32, u32)>,
    /// Maximum tree depth it was grown with.
    pub max_depth: u32,
    /// Frames per tree.
    pub frames_per_tree: u32,
    /// Pixels per frame.
    pub pixels_per_frame: u32,
    /// Candidate features per node.
    pub features_per_node: u32,
    /// Seed.
    pub seed: u64,
    /// Wall-clock training time, seconds (loading frames included).
    pub train_seconds: f64,
    /// The motion prior of the training walks, for the temporal model (learned from the
    /// training frames' ground-truth poses, [`MotionPrior::learn`]); `None` in models of format
    /// version 2 and before, and when no training walk had two frames.
    pub motion: Option<MotionPrior>,
}

/// How a frame is localized.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LocalizeConfig {
    /// Pixels with depth drawn from the frame and pushed through the forest.
    pub pixels: usize,
    /// Pose search.
    pub ransac: RansacConfig,
}

impl LocalizeConfig {
    /// Checks what the types cannot express: counts of at least 1, an inlier share in [0, 1],
    /// a positive metric and a non-negative pixel inlier threshold.
    pub fn validate(&self) -> Result<(), ForestError> {
        let bad = |m: &str| Err(ForestError::InvalidConfig(m.to_string()));
        let r = &self.ransac;
        if self.pixels == 0 || r.hypotheses == 0 || r.batch_size == 0 {
            return bad("pixels, hypotheses and batch size must be at least 1");
        }
        if !(0.0..=1.0).contains(&r.min_inlier_fraction) {
            return bad("the minimum inlier fraction must be between 0 and 1");
        }
        if !(r.inlier_threshold_m.is_finite() && r.inlier_threshold_m > 0.0) {
            return bad("the inlier threshold must be a positive number of metres");
        }
        if !(r.inlier_threshold_px.is_finite() && r.inlier_threshold_px >= 0.0) {
            return bad("the pixel inlier threshold must be a non-negative number of pixels");
        }
        Ok(())
    }
}

impl Default for LocalizeConfig {
    fn default() -> Self {
        LocalizeConfig {
            pixels: 5000,
            ransac: RansacConfig::default(),
        }
    }
}

/// A trained SCoRe forest.
#[derive(Debug, Clone, PartialEq)]
pub struct Forest {
    /// The trees.
    pub trees: Vec<Tree>,
    /// Provenance.
    pub info: TrainingInfo,
}

const TREE: u64 = 10;
const FRAME: u64 = 11;
const LOCALIZE: u64 = 12;
const REFILL: u64 = 13;
const REFILL_FRAMES: u64 = 14;

impl Forest {
    /// Train on `frames` seen by `camera` (see the module docs). Progress bars are drawn on
    /// stderr when it is a terminal. The frames carry no order, so the model has no motion
    /// prior ([`TrainingInfo::motion`]); [`crate::dataset::train_on_dataset`] adds its walks'.
    pub fn train<S: FrameSource + ?Sized>(
        frames: &S,
        camera: DepthCamera,
        config: &ForestConfig,
    ) -> Result<Forest, ForestError> {
        config.validate()?;
        if frames.is_empty() {
            return Err(ForestError::NoTrainingFrames);
        }
        let start = Instant::now();
        let first = frames.load(0)?.image;
        let image_size = Some((first.width() as u32, first.height() as u32));
        let mut trees = Vec::with_capacity(config.trees);
        for t in 0..config.trees {
            trees.push(train_one_tree(frames, camera, config, t)?);
        }
        let info = TrainingInfo {
            camera,
            image_size,
            max_depth: config.tree.max_depth as u32,
            frames_per_tree: config.frames_per_tree.min(frames.len()) as u32,
            pixels_per_frame: config.pixels_per_frame as u32,
            features_per_node: config.tree.features_per_node as u32,
            seed: config.seed,
            train_seconds: start.elapsed().as_secs_f64(),
            motion: None,
        };
        Ok(Forest { trees, info })
    }

    /// Whether a frame of `width`×`height` can be localized with the training camera: an error
    /// naming both sizes where the model recorded another size (its intrinsics would be wrong).
    pub fn check_frame_size(&self, width: usize, height: usize) -> Result<(), ForestError> {
        match self.info.image_size {
            Some((w, h)) if (w as usize, h as usize) != (width, height) => Err(ForestError::FrameSize {
                width,
                height,
                expected_width: w,
                expected_height: h,
            }),
            _ => Ok(()),
        }
    }

    /// Push pixels `(u, v)` (each with depth) through every tree: the camera point of each and
    /// the modes of all leaves it reaches.
    pub fn observations(
        &self,
        image: &RgbdImage,
        camera: &DepthCamera,
        pixels: &[(u16, u16)],
    ) -> Observations {
        let focal = camera.focal();
        // Each tree's leaf for every pixel, one tree at a time (its nodes stay in cache), pixels
        // in parallel chunks; then the observations in pixel order without a list per pixel
        // (the per-pixel lists were a fifth of localization under `perf`).
        let leaves: Vec<Vec<u32>> = self
            .trees
            .iter()
            .map(|tree| {
                pixels
                    .par_chunks(256)
                    .flat_map_iter(|chunk| {
                        chunk.iter().map(|&(u, v)| {
                            let d = image.depth(u as usize, v as usize);
                            tree.leaf_index(image, focal, u, v, d)
                        })
                    })
                    .collect()
            })
            .collect();
        let mut obs = Observations::new();
        for (i, &(u, v)) in pixels.iter().enumerate() {
            let d = image.depth(u as usize, v as usize);
            let cam = camera.backproject(u as f64, v as f64, d as f64);
            let footprint = d as f64 / camera.fx.min(camera.fy);
            let modes = self.trees.iter().zip(&leaves).flat_map(|(tree, leaves)| {
                tree.leaves()[leaves[i] as usize]
                    .iter()
                    .map(|m| (m.position.map(|x| x as f64), m.weight))
            });
            obs.push_pixel(cam, footprint, modes);
        }
        obs
    }

    /// Camera-to-world pose of a frame, or why there is none. `seed` fixes the pixel sample and
    /// RANSAC draws (use e.g. the frame number for reproducible evaluation).
    pub fn localize(
        &self,
        image: &RgbdImage,
        camera: &DepthCamera,
        config: &LocalizeConfig,
        seed: u64,
    ) -> Result<RansacPose, NoPose> {
        let (obs, mut rng) = self.frame_observations(image, camera, config, seed);
        preemptive_ransac(&obs, &config.ransac, &mut rng)
    }

    /// [`Forest::localize`] with the frame's best distinct runners-up and the poses `priors`
    /// (the previous frame's hypotheses, say) refine to (its `best` is the pose `localize`
    /// gives with the same seed): what the temporal model chooses from.
    pub fn localize_hypotheses(
        &self,
        image: &RgbdImage,
        camera: &DepthCamera,
        config: &LocalizeConfig,
        keep: &HypothesesConfig,
        priors: &[Pose],
        seed: u64,
    ) -> RansacHypotheses {
        let (obs, mut rng) = self.frame_observations(image, camera, config, seed);
        preemptive_ransac_hypotheses(&obs, &config.ransac, keep, priors, &mut rng)
    }

    /// `pose` refined on up to `pixels` of the frame's pixels with depth (drawn with `seed`),
    /// when the refined pose is accepted ([`refine_pose`]).
    pub fn refine(
        &self,
        image: &RgbdImage,
        camera: &DepthCamera,
        config: &LocalizeConfig,
        pixels: usize,
        pose: &CamToWorld,
        seed: u64,
    ) -> Option<RansacPose> {
        let many = LocalizeConfig {
            pixels,
            ..config.clone()
        };
        let (obs, _) = self.frame_observations(image, camera, &many, seed);
        refine_pose(&obs, &config.ransac, &pose.0)
    }

    /// The frame's sampled pixels through the forest, and the generator RANSAC continues with.
    fn frame_observations(
        &self,
        image: &RgbdImage,
        camera: &DepthCamera,
        config: &LocalizeConfig,
        seed: u64,
    ) -> (Observations, ChaCha8Rng) {
        let mut rng = derived_rng(seed, &[LOCALIZE]);
        let valid = image.valid_pixels();
        let pixels: Vec<(u16, u16)> = if valid.len() <= config.pixels {
            valid
        } else {
            let mut idx = sample(&mut rng, valid.len(), config.pixels).into_vec();
            idx.sort_unstable();
            idx.into_iter().map(|i| valid[i]).collect()
        };
        (self.observations(image, camera, &pixels), rng)
    }
}

fn train_one_tree<S: FrameSource + ?Sized>(
    frames: &S,
    camera: DepthCamera,
    config: &ForestConfig,
    t: usize,
) -> Result<Tree, ForestError> {
    let mut rng = derived_rng(config.seed, &[TREE, t as u64]);
    let n = config.frames_per_tree.min(frames.len());
    let mut chosen = sample(&mut rng, frames.len(), n).into_vec();
    chosen.sort_unstable();
    let loading = bar(
        chosen.len() as u64,
        &format!("tree {}/{}: frames", t + 1, config.trees),
    );
    let loaded: Vec<(TrainingFrame, Vec<Sample>)> = chosen
        .par_iter()
        .enumerate()
        .map(|(local, &i)| {
            let frame = frames.load(i)?;
            let mut rng = derived_rng(config.seed, &[FRAME, t as u64, i as u64]);
            let samples = label_pixels(
                &frame.image,
                &frame.pose,
                &camera,
                local as u32,
                config.pixels_per_frame,
                &mut rng,
            );
            loading.inc(1);
            Ok((frame, samples))
        })
        .collect::<Result<_, ForestError>>()?;
    loading.finish_and_clear();
    let mut images = Vec::with_capacity(loaded.len());
    let mut poses = Vec::with_capacity(loaded.len());
    let mut samples = Vec::new();
    for (frame, s) in loaded {
        images.push(frame.image);
        poses.push(frame.pose);
        samples.extend(s);
    }
    let growing = bar(
        samples.len() as u64,
        &format!("tree {}/{}: pixels in leaves", t + 1, config.trees),
    );
    let seed = derived_seed(config.seed, &[TREE, t as u64, 1]);
    let refill = config.refill_pixels_per_frame > 0;
    let tree = grow_tree(
        &images,
        camera.focal(),
        &mut samples,
        &config.tree,
        seed,
        !refill,
        &growing,
    );
    growing.finish_and_clear();
    drop(samples);
    if !refill {
        return Ok(tree);
    }
    let refill_set: Vec<usize> = if config.refill_frames == 0 {
        chosen.clone()
    } else {
        let mut rng = derived_rng(config.seed, &[REFILL_FRAMES, t as u64]);
        let mut set = sample(&mut rng, frames.len(), config.refill_frames.min(frames.len())).into_vec();
        set.sort_unstable();
        set
    };
    let refilling = bar(
        refill_set.len() as u64,
        &format!("tree {}/{}: refilling leaves", t + 1, config.trees),
    );
    let label = |k: usize| -> Result<(Cow<'_, RgbdImage>, Vec<Sample>), ForestError> {
        let i = refill_set[k];
        let (image, pose) = match chosen.binary_search(&i) {
            Ok(local) => (Cow::Borrowed(&images[local]), poses[local]),
            Err(_) => {
                let f = frames.load(i)?;
                (Cow::Owned(f.image), f.pose)
            }
        };
        let mut rng = derived_rng(config.seed, &[REFILL, t as u64, i as u64]);
        let samples = label_pixels(
            &image,
            &pose,
            &camera,
            0,
            config.refill_pixels_per_frame,
            &mut rng,
        );
        refilling.inc(1);
        Ok((image, samples))
    };
    let tree = refill_leaves(
        tree,
        refill_set.len(),
        camera.focal(),
        label,
        &config.tree.mean_shift,
        derived_seed(config.seed, &[TREE, t as u64, 2]),
    )?;
    refilling.finish_and_clear();
    Ok(tree)
}

/// Up to `count` random pixels with depth of an image (stored as image `image_index`) seen from
/// `pose`, with their scene coordinates.
fn label_pixels(
    image: &RgbdImage,
    pose: &CamToWorld,
    camera: &DepthCamera,
    image_index: u32,
    count: usize,
    rng: &mut ChaCha8Rng,
) -> Vec<Sample> {
    let valid = image.valid_pixels();
    let picked: Vec<usize> = if valid.len() <= count {
        (0..valid.len()).collect()
    } else {
        sample(rng, valid.len(), count).into_vec()
    };
    picked
        .into_iter()
        .map(|k| {
            let (u, v) = valid[k];
            let depth = image.depth(u as usize, v as usize);
            let w = pose
                .0
                .transform_point(camera.backproject(u as f64, v as f64, depth as f64));
            Sample {
                image: image_index,
                u,
                v,
                depth,
                world: w.map(|x| x as f32),
            }
        })
        .collect()
}

fn bar(len: u64, message: &str) -> ProgressBar {
    vidloc_data::progress::bar(len, message)
}
