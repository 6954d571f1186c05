//! Resizing and cropping: the image geometry shared by colour and depth (depth is resampled
//! nearest-neighbour so that invalid pixels are never blended into valid ones).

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
///
/// The same filter as `image::imageops::resize(.., FilterType::Triangle)` (kernel support scaled
/// by the shrink ratio, pixel centres aligned, weights normalised), computed separably on three
/// channels instead of through `image`'s four-channel float buffers (about twice as fast here);
/// results agree with `image`'s to within one grey level.
pub fn resize_rgb(img: &RgbImage, width: u32, height: u32) -> RgbImage {
    if img.width == width && img.height == height {
        return img.clone();
    }
    let (sw, sh) = (img.width as usize, img.height as usize);
    let (w, h) = (width as usize, height as usize);
    if sw == 0 || sh == 0 || w == 0 || h == 0 {
        return RgbImage {
            width,
            height,
            data: vec![0; w * h * 3],
        };
    }
    // Vertical pass: `h` rows of `sw` pixels, in float.
    let mut tmp = vec![0f32; h * sw * 3];
    for (oy, (start, ws)) in triangle_taps(sh, h).into_iter().enumerate() {
        let row = &mut tmp[oy * sw * 3..(oy + 1) * sw * 3];
        for (k, &wt) in ws.iter().enumerate() {
            let src = &img.data[(start + k) * sw * 3..(start + k + 1) * sw * 3];
            for (acc, &v) in row.iter_mut().zip(src) {
                *acc += wt * v as f32;
            }
        }
    }
    // Horizontal pass, rounding to the nearest level.
    let xt = triangle_taps(sw, w);
    let mut data = vec![0u8; w * h * 3];
    for y in 0..h {
        let src = &tmp[y * sw * 3..(y + 1) * sw * 3];
        let dst = &mut data[y * w * 3..(y + 1) * w * 3];
        for (ox, (start, ws)) in xt.iter().enumerate() {
            let mut acc = [0f32; 3];
            for (k, &wt) in ws.iter().enumerate() {
                let p = &src[(start + k) * 3..(start + k) * 3 + 3];
                acc[0] += wt * p[0];
                acc[1] += wt * p[1];
                acc[2] += wt * p[2];
            }
            for c in 0..3 {
                dst[ox * 3 + c] = acc[c].round().clamp(0.0, 255.0) as u8;
            }
        }
    }
    RgbImage { width, height, data }
}

/// For each of `dst` output samples, the first source index and the normalised triangle weights
/// of the source samples it reads (the tap placement of `image`'s resampler).
fn triangle_taps(src: usize, dst: usize) -> Vec<(usize, Vec<f32>)> {
    let ratio = src as f32 / dst as f32;
    let sratio = ratio.max(1.0);
    let support = sratio;
    (0..dst)
        .map(|o| {
            let centre = (o as f32 + 0.5) * ratio;
            let left = ((centre - support).floor() as i64).clamp(0, src as i64 - 1) as usize;
            let right = ((centre + support).ceil() as i64).clamp(left as i64 + 1, src as i64) as usize;
            let centre = centre - 0.5;
            let mut ws: Vec<f32> = (left..right)
                .map(|i| (1.0 - ((i as f32 - centre) / sratio).abs()).max(0.0))
                .collect();
            let sum: f32 = ws.iter().sum();
            if sum > 0.0 {
                ws.iter_mut().for_each(|w| *w /= sum);
            }
            (left, ws)
        })
        .collect()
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
