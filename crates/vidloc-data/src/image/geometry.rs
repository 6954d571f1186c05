//! Resizing and cropping: the image geometry shared by colour and depth (depth is resampled
//! nearest-neighbour so that invalid pixels are never blended into valid ones).

use ::image::imageops::{self, FilterType};
use ::image::{ImageBuffer, Rgb};
use rand::Rng;

use super::{DepthImage, RgbImage};

/// Where a crop window is placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum CropMode {
    /// Centred (evaluation).
    Centre,
    /// Uniformly random position (training augmentation).
    Random,
}

/// The size of an image of `width × height` scaled (aspect preserved) so that its shorter side
/// is `shorter`.
pub fn resize_shorter_side(width: u32, height: u32, shorter: u32) -> (u32, u32) {
    let s = shorter as f64 / width.min(height) as f64;
    let scale = |v: u32| ((v as f64 * s).round() as u32).max(1);
    if width <= height {
        (shorter, scale(height))
    } else {
        (scale(width), shorter)
    }
}

/// The smallest aspect-preserving size of a `width × height` image that covers
/// `target_w × target_h` (the size to resize to before a centre crop to the target).
pub fn cover_size(width: u32, height: u32, target_w: u32, target_h: u32) -> (u32, u32) {
    let s = (target_w as f64 / width as f64).max(target_h as f64 / height as f64);
    let w = ((width as f64 * s).round() as u32).max(target_w);
    let h = ((height as f64 * s).round() as u32).max(target_h);
    (w, h)
}

/// Top-left corner of a `crop_w × crop_h` window inside `src_w × src_h`. Panics never; a crop
/// larger than the source is clamped to origin 0.
pub fn crop_origin(
    src_w: u32,
    src_h: u32,
    crop_w: u32,
    crop_h: u32,
    mode: CropMode,
    rng: &mut impl Rng,
) -> (u32, u32) {
    let free_x = src_w.saturating_sub(crop_w);
    let free_y = src_h.saturating_sub(crop_h);
    match mode {
        CropMode::Centre => (free_x / 2, free_y / 2),
        CropMode::Random => (rng.random_range(0..=free_x), rng.random_range(0..=free_y)),
    }
}

/// Bilinear (triangle filter, antialiased when shrinking) resize of an RGB image.
pub fn resize_rgb(img: &RgbImage, width: u32, height: u32) -> RgbImage {
    if img.width == width && img.height == height {
        return img.clone();
    }
    let buf: ImageBuffer<Rgb<u8>, &[u8]> = ImageBuffer::from_raw(img.width, img.height, img.data.as_slice())
        .expect("RgbImage size matches data");
    let out = imageops::resize(&buf, width, height, FilterType::Triangle);
    RgbImage {
        width,
        height,
        data: out.into_raw(),
    }
}

/// Nearest-neighbour resize of a depth map.
pub fn resize_depth_nearest(img: &DepthImage, width: u32, height: u32) -> DepthImage {
    if img.width == width && img.height == height {
        return img.clone();
    }
    let src_x: Vec<usize> = (0..width).map(|x| nearest(x, width, img.width)).collect();
    let mut data = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height {
        let row = nearest(y, height, img.height) * img.width as usize;
        data.extend(src_x.iter().map(|&x| img.data[row + x]));
    }
    DepthImage { width, height, data }
}

/// Source index of destination pixel `i` (pixel centres aligned).
fn nearest(i: u32, dst: u32, src: u32) -> usize {
    let s = ((i as f64 + 0.5) * src as f64 / dst as f64).floor() as usize;
    s.min(src as usize - 1)
}

/// Crops a row-major `channels`-interleaved buffer.
pub(crate) fn crop_buffer<T: Copy>(
    data: &[T],
    width: u32,
    channels: usize,
    (x, y): (u32, u32),
    (w, h): (u32, u32),
) -> Vec<T> {
    let mut out = Vec::with_capacity(w as usize * h as usize * channels);
    for row in y..y + h {
        let start = (row as usize * width as usize + x as usize) * channels;
        out.extend_from_slice(&data[start..start + w as usize * channels]);
    }
    out
}

impl RgbImage {
    /// The `w × h` window at `origin` (must lie inside the image).
    pub fn crop(&self, origin: (u32, u32), w: u32, h: u32) -> RgbImage {
        RgbImage {
            width: w,
            height: h,
            data: crop_buffer(&self.data, self.width, 3, origin, (w, h)),
        }
    }
}

impl DepthImage {
    /// The `w × h` window at `origin` (must lie inside the image).
    pub fn crop(&self, origin: (u32, u32), w: u32, h: u32) -> DepthImage {
        DepthImage {
            width: w,
            height: h,
            data: crop_buffer(&self.data, self.width, 1, origin, (w, h)),
        }
    }
}
