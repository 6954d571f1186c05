//! The frame → tensor chain shared by training, validation and prediction, so that a trained
//! model always sees input prepared exactly as in training: frames are stored (and cached) with
//! their shorter side at `data.resize` pixels, then cropped to `data.crop` — at random with
//! colour jitter in training when augmentation is on, centred otherwise — and mapped to
//! `[-1, 1]` per colour channel (what the pretrained backbones expect; depth stays in metres).

use vidloc_data::image::{ColorJitter, CropMode, InputMode, Normalization, StoreSpec, View, image_size};
use vidloc_data::{DataError, Frame};

use crate::config::TrainConfig;

/// Colour `(x − 0.5) / 0.5`: `[0, 1]` → `[-1, 1]`; depth unchanged (metres, 0 = no reading).
pub const INPUT_NORMALIZATION: Normalization = Normalization {
    mean: [0.5; 3],
    std: [0.5; 3],
    depth_mean: 0.0,
    depth_std: 1.0,
};

/// The stored size for frames like `frame` (its image is read to learn the original size).
pub fn store_spec(config: &TrainConfig, frame: &Frame) -> Result<StoreSpec, DataError> {
    let mode = config.data.input;
    let (width, height) = if mode.uses_color() {
        image_size(&frame.color)?
    } else {
        let path = frame.depth.as_ref().ok_or_else(|| DataError::File {
            path: frame.color.clone(),
            reason: format!("frame has no depth image but input mode {mode} needs one"),
        })?;
        image_size(path)?
    };
    store_spec_for_size(config, width, height).map_err(|e| DataError::File {
        path: frame.color.clone(),
        reason: e.to_string(),
    })
}

/// `data.crop` larger than the frames as stored (after `data.resize`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "data.crop {}x{} is larger than the stored frame {}x{} (data.resize = {resize})",
    crop[0], crop[1], stored[0], stored[1]
)]
pub struct CropTooLarge {
    pub crop: [u32; 2],
    pub stored: [u32; 2],
    pub resize: u32,
}

/// The stored size for frames of `width × height` pixels; an error when `data.crop` does not
/// fit inside it.
pub fn store_spec_for_size(config: &TrainConfig, width: u32, height: u32) -> Result<StoreSpec, CropTooLarge> {
    let spec = StoreSpec::shorter_side(width, height, config.data.resize, config.data.input);
    let [cw, ch] = config.data.crop;
    if cw > spec.width || ch > spec.height {
        return Err(CropTooLarge {
            crop: config.data.crop,
            stored: [spec.width, spec.height],
            resize: config.data.resize,
        });
    }
    Ok(spec)
}

/// Training view: random crop and jitter as `[augment]` says.
pub fn train_view(config: &TrainConfig) -> View {
    let aug = &config.augment;
    let [width, height] = config.data.crop;
    let jitter = (aug.enabled && config.data.input != InputMode::Depth).then_some(ColorJitter {
        brightness: aug.brightness,
        contrast: aug.contrast,
        saturation: aug.saturation,
    });
    let crop = if aug.enabled && aug.random_crop {
        CropMode::Random
    } else {
        CropMode::Centre
    };
    View {
        width,
        height,
        crop,
        jitter,
        norm: INPUT_NORMALIZATION,
    }
}

/// Evaluation view: centre crop, no augmentation.
pub fn eval_view(config: &TrainConfig) -> View {
    let [width, height] = config.data.crop;
    View {
        width,
        height,
        crop: CropMode::Centre,
        jitter: None,
        norm: INPUT_NORMALIZATION,
    }
}

/// Scales the colour channels of `frames` (`[frames × C × plane]`, normalised as
/// [`INPUT_NORMALIZATION`]) by `gains` in pixel space: `p' = p·g`, i.e. `x' = (x + 1)·g − 1`.
/// Depth channels (index ≥ 3) are untouched.
pub fn apply_channel_gains(frames: &mut [f32], channels: usize, plane: usize, gains: [f32; 3]) {
    for frame in frames.chunks_exact_mut(channels * plane) {
        for (c, gain) in gains.iter().enumerate().take(channels.min(3)) {
            for x in &mut frame[c * plane..(c + 1) * plane] {
                *x = (*x + 1.0) * gain - 1.0;
            }
        }
    }
}
