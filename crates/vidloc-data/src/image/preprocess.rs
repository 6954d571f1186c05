//! The preprocessing chain of one frame, in two stages so that the expensive first stage can be
//! cached (by `vidloc-cache`):
//!
//! 1. [`StoreSpec`]: decode, undistort (a distorted lens, [`crate::lens`]), resize (aspect
//!    preserved) to cover the stored size, centre crop to exactly that size → [`StoredFrame`]
//!    (8-bit colour, depth in metres).
//! 2. [`View`]: crop (centre or random) to the network's input size, optional colour jitter,
//!    per-channel normalisation → `C×H×W` `Vec<f32>`.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::tensor::{InputMode, Normalization, to_chw};
use super::{ColorJitter, DepthImage, JitterDraw, RgbImage, load_depth_scaled, load_rgb};
use super::{CropMode, cover_size, crop_origin, resize_depth_nearest, resize_rgb};
use crate::lens::CameraLens;
use crate::{DataError, Frame};

/// The size and channels frames are decoded to (and cached at).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct StoreSpec {
    pub width: u32,
    pub height: u32,
    pub mode: InputMode,
}

/// A frame's pixels at the stored size; the images the mode uses are present.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredFrame {
    pub rgb: Option<RgbImage>,
    pub depth: Option<DepthImage>,
}

impl StoreSpec {
    /// The stored size whose shorter side is `shorter` for frames of `width × height`
    /// (PoseNet-style "resize to 256").
    pub fn shorter_side(width: u32, height: u32, shorter: u32, mode: InputMode) -> StoreSpec {
        let (w, h) = super::resize_shorter_side(width, height, shorter);
        StoreSpec {
            width: w,
            height: h,
            mode,
        }
    }

    /// Decodes a frame and brings it to the stored size. `depth_units_per_metre` is the depth
    /// PNG scale of the dataset ([`crate::Dataset::depth_units_per_metre`]). The images are used
    /// as they are: see [`StoreSpec::decode_frame_undistorted`] for a distorted lens.
    pub fn decode_frame(&self, frame: &Frame, depth_units_per_metre: f64) -> Result<StoredFrame, DataError> {
        self.decode_frame_undistorted(frame, depth_units_per_metre, None)
    }

    /// [`StoreSpec::decode_frame`] for a frame taken with `lens` ([`crate::Dataset::color_lens`]):
    /// the images are undistorted to the lens's pinhole intrinsics (at their own size, with the
    /// table shared per camera and size, see [`CameraLens::undistorter`]) before they are
    /// resized. `None` decodes exactly as [`StoreSpec::decode_frame`].
    pub fn decode_frame_undistorted(
        &self,
        frame: &Frame,
        depth_units_per_metre: f64,
        lens: Option<&CameraLens>,
    ) -> Result<StoredFrame, DataError> {
        let rgb = if self.mode.uses_color() {
            let img = load_rgb(&frame.color)?;
            Some(match lens {
                Some(lens) => lens.undistort_rgb(&img),
                None => img,
            })
        } else {
            None
        };
        let depth = if self.mode.uses_depth() {
            let path = frame.depth.as_ref().ok_or_else(|| {
                DataError::file(
                    &frame.color,
                    format!("frame has no depth image but input mode {} needs one", self.mode),
                )
            })?;
            let img = load_depth_scaled(path, depth_units_per_metre)?;
            Some(match lens {
                Some(lens) => lens.undistort_depth(&img),
                None => img,
            })
        } else {
            None
        };
        Ok(self.fit(rgb.as_ref(), depth.as_ref()))
    }

    /// Frame `index` of `seq`, undistorted with the sequence's lens ([`crate::Sequence::lens`]).
    pub fn decode_sequence_frame(
        &self,
        seq: &crate::Sequence,
        index: usize,
        depth_units_per_metre: f64,
    ) -> Result<StoredFrame, DataError> {
        let frame = seq.frames.get(index).ok_or_else(|| DataError::Clip {
            what: format!("sequence {}", seq.name),
            reason: format!("no frame {index} in its {} frames", seq.frames.len()),
        })?;
        self.decode_frame_undistorted(frame, depth_units_per_metre, seq.lens.as_ref())
    }

    /// Brings decoded images (of any size) to the stored size: resized to cover it, aspect
    /// preserved, then centre-cropped. Images the mode does not use are dropped; a missing one
    /// the mode needs stays missing (callers check, naming their source).
    pub fn fit(&self, rgb: Option<&RgbImage>, depth: Option<&DepthImage>) -> StoredFrame {
        let rgb = rgb.filter(|_| self.mode.uses_color()).map(|img| {
            let (w, h) = cover_size(img.width, img.height, self.width, self.height);
            let img = resize_rgb(img, w, h);
            let origin = crop_origin(w, h, self.width, self.height, CropMode::Centre, &mut NoRng);
            img.crop(origin, self.width, self.height)
        });
        let depth = depth.filter(|_| self.mode.uses_depth()).map(|img| {
            let (w, h) = cover_size(img.width, img.height, self.width, self.height);
            let img = resize_depth_nearest(img, w, h);
            let origin = crop_origin(w, h, self.width, self.height, CropMode::Centre, &mut NoRng);
            img.crop(origin, self.width, self.height)
        });
        StoredFrame { rgb, depth }
    }
}

/// How a stored frame becomes a tensor.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct View {
    /// Tensor width (≤ stored width).
    pub width: u32,
    /// Tensor height (≤ stored height).
    pub height: u32,
    pub crop: CropMode,
    /// Colour augmentation, training only.
    pub jitter: Option<ColorJitter>,
    pub norm: Normalization,
}

impl View {
    /// Evaluation view: centre crop, no augmentation, ImageNet normalisation.
    pub fn eval(width: u32, height: u32) -> View {
        View {
            width,
            height,
            crop: CropMode::Centre,
            jitter: None,
            norm: Normalization::IMAGENET,
        }
    }

    /// Training view: random crop and default colour jitter, ImageNet normalisation.
    pub fn train(width: u32, height: u32) -> View {
        View {
            width,
            height,
            crop: CropMode::Random,
            jitter: Some(ColorJitter::default()),
            norm: Normalization::IMAGENET,
        }
    }

    /// Draws the random parts of the view (crop position, jitter factors) for frames stored at
    /// `stored_w × stored_h`.
    pub fn draw(&self, stored_w: u32, stored_h: u32, rng: &mut dyn RngCore) -> ViewDraw {
        let (w, h) = (self.width.min(stored_w), self.height.min(stored_h));
        let origin = crop_origin(stored_w, stored_h, w, h, self.crop, &mut &mut *rng);
        let jitter = self.jitter.as_ref().map(|j| j.sample(&mut &mut *rng));
        ViewDraw {
            origin,
            width: w,
            height: h,
            jitter,
        }
    }

    /// The `C×H×W` tensor of a stored frame (`C` = `mode.channels()`) under one fresh draw; the
    /// same crop is applied to colour and depth.
    pub fn tensor(&self, stored: &StoredFrame, mode: InputMode, rng: &mut dyn RngCore) -> Vec<f32> {
        let (sw, sh) = stored.size();
        let draw = self.draw(sw, sh, rng);
        self.tensor_drawn(stored, mode, &draw)
    }

    /// The `C×H×W` tensor of a stored frame under a given draw (to share one draw over a clip).
    pub fn tensor_drawn(&self, stored: &StoredFrame, mode: InputMode, draw: &ViewDraw) -> Vec<f32> {
        let rgb = stored
            .rgb
            .as_ref()
            .map(|c| c.crop(draw.origin, draw.width, draw.height));
        let depth = stored
            .depth
            .as_ref()
            .map(|d| d.crop(draw.origin, draw.width, draw.height));
        to_chw(
            rgb.as_ref(),
            depth.as_ref(),
            mode,
            &self.norm,
            draw.jitter.as_ref(),
        )
    }
}

/// The random choices of one application of a [`View`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewDraw {
    /// Top-left corner of the crop in the stored frame.
    pub origin: (u32, u32),
    pub width: u32,
    pub height: u32,
    pub jitter: Option<JitterDraw>,
}

impl StoredFrame {
    /// Width and height of the stored images.
    pub fn size(&self) -> (u32, u32) {
        match (&self.rgb, &self.depth) {
            (Some(c), _) => (c.width, c.height),
            (None, Some(d)) => (d.width, d.height),
            (None, None) => (0, 0),
        }
    }
}

/// The whole chain without a cache.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Preprocess {
    pub store: StoreSpec,
    pub view: View,
}

impl Preprocess {
    /// One frame's `C×H×W` tensor (a pinhole camera's: see [`StoreSpec::decode_sequence_frame`]
    /// for a distorted one).
    pub fn frame_chw(
        &self,
        frame: &Frame,
        depth_units_per_metre: f64,
        rng: &mut dyn RngCore,
    ) -> Result<Vec<f32>, DataError> {
        let stored = self.store.decode_frame(frame, depth_units_per_metre)?;
        Ok(self.view.tensor(&stored, self.store.mode, rng))
    }
}

/// Decodes and preprocesses frames in parallel (rayon). Frame `i` draws its augmentation from
/// stream `i` of a `ChaCha8Rng` seeded with `seed`, so the result does not depend on the thread
/// count.
pub fn load_frames_chw(
    pre: &Preprocess,
    frames: &[&Frame],
    depth_units_per_metre: f64,
    seed: u64,
) -> Result<Vec<Vec<f32>>, DataError> {
    frames
        .par_iter()
        .enumerate()
        .map(|(i, f)| {
            let mut rng = frame_rng(seed, i as u64);
            pre.frame_chw(f, depth_units_per_metre, &mut rng)
        })
        .collect()
}

/// The random stream of item `i` under `seed`.
pub fn frame_rng(seed: u64, i: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(i);
    rng
}

/// A random source for code paths that never draw (centre crops).
struct NoRng;

impl RngCore for NoRng {
    fn next_u32(&mut self) -> u32 {
        0
    }
    fn next_u64(&mut self) -> u64 {
        0
    }
    fn fill_bytes(&mut self, dst: &mut [u8]) {
        dst.fill(0)
    }
}
