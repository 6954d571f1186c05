//! The forest on a [`vidloc_data::Dataset`]: decoding its RGB-D frames, training on its training
//! split and localizing every frame of a split.
//!
//! Any RGB-D layout the data crate reads works (7-Scenes, vidloc's synthetic scenes, TUM RGB-D):
//! depth is decoded with the dataset's own units per metre and backprojected with the dataset's
//! depth intrinsics. A colour image of another size than the depth map is resized onto the depth
//! grid (features index both by the same pixel, as in Shotton et al., where the two Kinect images
//! are not registered either).

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use vidloc_data::image::{DepthImage, RgbImage, load_depth_scaled, load_rgb, resize_rgb};
use vidloc_data::{Dataset, Frame, Intrinsics, Split};

use crate::ForestError;
use crate::forest::{Forest, ForestConfig, FrameSource, LocalizeConfig, TrainingFrame};
use crate::image::{DepthCamera, RgbdImage};
use crate::ransac::{NoPose, RansacPose};
use crate::seed::derived_seed;

pub mod temporal;

/// The depth camera of `dataset` with the image size its intrinsics refer to.
pub fn depth_intrinsics(dataset: &Dataset) -> Result<Intrinsics, ForestError> {
    dataset
        .depth_intrinsics
        .ok_or_else(|| ForestError::NoDepthIntrinsics {
            root: dataset.root.clone(),
        })
}

/// The pinhole part of the intrinsics.
pub fn depth_camera(intrinsics: &Intrinsics) -> DepthCamera {
    DepthCamera {
        fx: intrinsics.fx,
        fy: intrinsics.fy,
        cx: intrinsics.cx,
        cy: intrinsics.cy,
    }
}

/// Decode a frame's depth (metres, with `units_per_metre` PNG units per metre) and colour. The
/// depth map must have the size of `intrinsics`.
pub fn load_rgbd(
    frame: &Frame,
    intrinsics: &Intrinsics,
    units_per_metre: f64,
) -> Result<RgbdImage, ForestError> {
    let depth_path = frame.depth.as_deref().ok_or_else(|| ForestError::MissingDepth {
        color: frame.color.clone(),
    })?;
    let depth = load_depth_scaled(depth_path, units_per_metre).map_err(vidloc_data::DataError::from)?;
    check_size(depth_path, depth.width, depth.height, intrinsics)?;
    rgbd_image(
        depth,
        load_rgb(&frame.color).map_err(vidloc_data::DataError::from)?,
    )
}

/// The forest's image of a decoded frame: depth in metres, and the colour image resized onto
/// the depth grid if its size differs (see the module docs).
pub fn rgbd_image(depth: DepthImage, rgb: RgbImage) -> Result<RgbdImage, ForestError> {
    let rgb = if (rgb.width, rgb.height) != (depth.width, depth.height) {
        resize_rgb(&rgb, depth.width, depth.height)
    } else {
        rgb
    };
    RgbdImage::new(depth.width as usize, depth.height as usize, depth.data, rgb.data)
}

/// The seed of the pixel and RANSAC draws of frame `frame` of the `sequence`-th sequence of a
/// split, derived from `seed`: results do not depend on which frames are localized together.
pub fn frame_seed(seed: u64, sequence: usize, frame: usize) -> u64 {
    derived_seed(seed, &[sequence as u64, frame as u64])
}

fn check_size(path: &Path, width: u32, height: u32, k: &Intrinsics) -> Result<(), ForestError> {
    if (width, height) != (k.width, k.height) {
        return Err(ForestError::DepthSize {
            path: path.to_path_buf(),
            width,
            height,
            expected_width: k.width,
            expected_height: k.height,
        });
    }
    Ok(())
}

/// The frames of one split, decoded on demand (so training holds only one tree's frames).
pub struct DatasetFrames<'a> {
    frames: Vec<&'a Frame>,
    intrinsics: Intrinsics,
    units_per_metre: f64,
}

impl<'a> DatasetFrames<'a> {
    /// The frames of `split` of `dataset`.
    pub fn new(dataset: &'a Dataset, split: Split) -> Result<DatasetFrames<'a>, ForestError> {
        Ok(DatasetFrames {
            frames: dataset.frames(split).collect(),
            intrinsics: depth_intrinsics(dataset)?,
            units_per_metre: dataset.depth_units_per_metre(),
        })
    }
}

impl FrameSource for DatasetFrames<'_> {
    fn len(&self) -> usize {
        self.frames.len()
    }
    fn load(&self, i: usize) -> Result<TrainingFrame, ForestError> {
        let f = self.frames[i];
        Ok(TrainingFrame {
            image: load_rgbd(f, &self.intrinsics, self.units_per_metre)?,
            pose: f.pose,
        })
    }
}

/// Train a forest on the training split of `dataset`, with the motion prior of its training
/// walks for the temporal model ([`TrainingInfo::motion`](crate::TrainingInfo::motion)).
pub fn train_on_dataset(dataset: &Dataset, config: &ForestConfig) -> Result<Forest, ForestError> {
    let frames = DatasetFrames::new(dataset, Split::Train)?;
    let mut forest = Forest::train(&frames, depth_camera(&frames.intrinsics), config)?;
    forest.info.motion = temporal::training_motion_prior(dataset).ok();
    Ok(forest)
}

/// The outcome of localizing one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameEstimate {
    /// Frame number within its sequence.
    pub index: usize,
    /// The pose, or why there is none.
    pub result: Result<RansacPose, NoPose>,
    /// Milliseconds spent decoding the frame's images.
    pub load_ms: f64,
    /// Milliseconds spent localizing it (forest and RANSAC; decoding excluded).
    pub localize_ms: f64,
}

/// The outcomes of one sequence, in the sequence's frame order.
#[derive(Debug, Clone, PartialEq)]
pub struct SequenceEstimates {
    /// Sequence name.
    pub sequence: String,
    /// One entry per frame.
    pub frames: Vec<FrameEstimate>,
}

/// Localize every frame of `split`, one frame at a time (each frame uses all cores, so the times
/// are per-frame latencies). Frame `i` of sequence `s` uses [`frame_seed`]`(seed, s, i)`, so
/// results do not depend on which frames are evaluated together.
pub fn localize_split(
    forest: &Forest,
    dataset: &Dataset,
    split: Split,
    config: &LocalizeConfig,
    seed: u64,
) -> Result<Vec<SequenceEstimates>, ForestError> {
    let sequences = localize_each(forest, dataset, split, seed, |image, camera, seed| {
        forest.localize(image, camera, config, seed)
    })?;
    Ok(sequences
        .into_iter()
        .map(|(sequence, frames)| SequenceEstimates {
            sequence,
            frames: frames
                .into_iter()
                .map(|f| FrameEstimate {
                    index: f.index,
                    result: f.result,
                    load_ms: f.load_ms,
                    localize_ms: f.localize_ms,
                })
                .collect(),
        })
        .collect())
}

/// The dataset's depth intrinsics and camera, once the forest is known to take its frame size.
pub(crate) fn checked_camera(
    forest: &Forest,
    dataset: &Dataset,
) -> Result<(Intrinsics, DepthCamera), ForestError> {
    let intrinsics = depth_intrinsics(dataset)?;
    forest
        .check_frame_size(intrinsics.width as usize, intrinsics.height as usize)
        .map_err(|e| ForestError::Data(vidloc_data::DataError::file(&dataset.root, e.to_string())))?;
    let camera = depth_camera(&intrinsics);
    Ok((intrinsics, camera))
}

/// A sequence's name and its frames' outcomes, in order.
pub(crate) type SequenceOf<R> = (String, Vec<Localized<R>>);

/// One frame's outcome of [`localize_each`].
pub(crate) struct Localized<R> {
    pub index: usize,
    pub result: R,
    pub load_ms: f64,
    pub localize_ms: f64,
}

/// `localize(image, camera, seed)` on every frame of `split`, per sequence (name and frames in
/// order), seeded and timed as [`localize_split`] describes.
pub(crate) fn localize_each<R: Send>(
    forest: &Forest,
    dataset: &Dataset,
    split: Split,
    seed: u64,
    localize: impl Fn(&RgbdImage, &DepthCamera, u64) -> R + Sync,
) -> Result<Vec<SequenceOf<R>>, ForestError> {
    let (intrinsics, camera) = checked_camera(forest, dataset)?;
    let units = dataset.depth_units_per_metre();
    let bar = vidloc_data::progress::bar(dataset.frame_count(split) as u64, "localizing");
    let mut out = Vec::new();
    for (s, seq) in dataset.sequences(split).enumerate() {
        // Frames in parallel (each seeded by its index, so the results do not depend on the
        // order): one frame's preemptive RANSAC alone keeps the cores busy only in short bursts.
        let frames = seq
            .frames
            .par_iter()
            .map(|frame| {
                let t0 = Instant::now();
                let image = load_rgbd(frame, &intrinsics, units)?;
                let t1 = Instant::now();
                let result = localize(&image, &camera, frame_seed(seed, s, frame.index));
                let t2 = Instant::now();
                bar.inc(1);
                Ok(Localized {
                    index: frame.index,
                    result,
                    load_ms: 1e3 * (t1 - t0).as_secs_f64(),
                    localize_ms: 1e3 * (t2 - t1).as_secs_f64(),
                })
            })
            .collect::<Result<Vec<_>, ForestError>>()?;
        out.push((seq.name.clone(), frames));
    }
    bar.finish_and_clear();
    Ok(out)
}
