//! The frame → tensor chain shared by training, validation and prediction, so that a trained
//! model always sees input prepared exactly as in training: frames are stored (and cached) with
//! their shorter side at `data.resize` pixels, then cropped to `data.crop` — at random with
//! colour jitter in training when augmentation is on, centred otherwise — and mapped to
//! `[-1, 1]` per colour channel (what the pretrained backbones expect; depth stays in metres).

use vidloc_data::image::{
    ColorJitter, CropMode, InputMode, Normalization, StoreSpec, View, cover_size, image_size,
};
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
    let (width, height) = frame_size(config, frame)?;
    Ok(store_spec_for_size(config, width, height))
}

/// Width and height of `frame`'s image that the input mode reads (colour, else depth).
pub fn frame_size(config: &TrainConfig, frame: &Frame) -> Result<(u32, u32), DataError> {
    let mode = config.data.input;
    if mode.uses_color() {
        Ok(image_size(&frame.color)?)
    } else {
        let path = frame.depth.as_ref().ok_or_else(|| DataError::File {
            path: frame.color.clone(),
            reason: format!("frame has no depth image but input mode {mode} needs one"),
        })?;
        Ok(image_size(path)?)
    }
}

/// `crop` (`[width, height]`) in the orientation of `width × height` frames: a landscape crop
/// is turned to portrait (its sides swapped) for portrait frames and the other way round, so
/// that a recipe written for landscape video trains on a phone's portrait video as it is. Square
/// crops and square frames keep the crop as given. Training resolves `data.crop` with this once,
/// from its first training frame, and records the result in the run's `config.toml`; prediction
/// uses the run's crop as recorded, whatever the new frames' orientation.
pub fn oriented_crop(crop: [u32; 2], width: u32, height: u32) -> [u32; 2] {
    let [cw, ch] = crop;
    let frame_portrait = height > width;
    let frame_landscape = width > height;
    if (frame_portrait && cw > ch) || (frame_landscape && ch > cw) {
        [ch, cw]
    } else {
        crop
    }
}

/// The stored size for frames of `width × height` pixels: the shorter side at `data.resize`
/// (aspect preserved), or larger where that would not cover `data.crop` (a frame whose aspect
/// ratio differs from the crop's: a square frame under a 4:3 crop is stored at the crop's
/// width). The crop is then cut from the centre (or at random in training), so any valid
/// image, of any size and aspect ratio, becomes network input.
pub fn store_spec_for_size(config: &TrainConfig, width: u32, height: u32) -> StoreSpec {
    let mode = config.data.input;
    let spec = StoreSpec::shorter_side(width, height, config.data.resize, mode);
    let [cw, ch] = config.data.crop;
    if cw <= spec.width && ch <= spec.height {
        return spec;
    }
    let (w, h) = cover_size(width, height, cw, ch);
    StoreSpec {
        width: w,
        height: h,
        mode,
    }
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
