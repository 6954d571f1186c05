//! Raw Bayer images, as the Oxford RobotCar cameras record them: one 8-bit sample per pixel,
//! each pixel behind a red, green or blue filter in a repeating 2×2 tile.
//!
//! **Which files are raw.** As in the RobotCar SDK's `image.load_image`, the camera is recognised
//! from the image's directory: `stereo/centre`, `stereo/left`, `stereo/right` (Bumblebee XB3) are
//! [`BayerPattern::Gbrg`], `mono_left`, `mono_right`, `mono_rear` (Grasshopper2) are
//! [`BayerPattern::Rggb`]. [`super::load_rgb`] demosaics those and decodes every other file as an
//! ordinary colour image.
//!
//! **Demosaicing** is bilinear: every missing channel of a pixel is the mean of the samples of
//! that colour among its eight neighbours (green: the 2 or 4 axial neighbours; red and blue: the
//! 2 axial or 4 diagonal ones). In the interior this is exactly the classic bilinear kernel
//! (`colour_demosaicing.demosaicing_CFA_Bayer_bilinear`, which the SDK uses); at the border the
//! mean is over the neighbours that exist, where the SDK's convolution would darken the edge
//! pixels. Undistortion (the SDK's camera models and look-up tables) is out of scope: the
//! networks learn on the distorted images, as MapNet and the VidLoc paper do.

use std::path::Path;

use super::{ImageHeader, RgbImage};
use crate::ImageError;

/// The colour filter layout of the 2×2 tile, named by its four pixels in reading order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum BayerPattern {
    /// `G B / R G`: the RobotCar stereo camera.
    Gbrg,
    /// `R G / G B`: the RobotCar mono cameras.
    Rggb,
    /// `G R / B G`.
    Grbg,
    /// `B G / G R`.
    Bggr,
}

impl BayerPattern {
    /// Channel (0 red, 1 green, 2 blue) of the pixel at `(row, col)`.
    #[inline]
    pub fn channel(self, row: usize, col: usize) -> usize {
        let tile: [[usize; 2]; 2] = match self {
            BayerPattern::Gbrg => [[1, 2], [0, 1]],
            BayerPattern::Rggb => [[0, 1], [1, 2]],
            BayerPattern::Grbg => [[1, 0], [2, 1]],
            BayerPattern::Bggr => [[2, 1], [1, 0]],
        };
        tile[row % 2][col % 2]
    }

    /// The pattern of a RobotCar camera image, recognised from its directory (see the module
    /// docs); `None` for any other file.
    pub fn of_robotcar_path(path: &Path) -> Option<BayerPattern> {
        let dir = path.parent()?;
        let name = dir.file_name()?.to_str()?;
        let parent = dir.parent().and_then(|p| p.file_name()).and_then(|n| n.to_str());
        match (parent, name) {
            (Some("stereo"), "centre" | "left" | "right") => Some(BayerPattern::Gbrg),
            (_, "mono_left" | "mono_right" | "mono_rear") => Some(BayerPattern::Rggb),
            _ => None,
        }
    }
}

/// Why an image with this header cannot be a raw Bayer mosaic (not 8-bit single channel, or a
/// size that cuts a 2×2 tile), or `None` if it can.
pub fn raw_header_problem(h: &ImageHeader) -> Option<String> {
    if h.bits_per_channel != 8 || h.channels != 1 {
        Some(format!(
            "expected a raw 8-bit single-channel Bayer image (RobotCar camera), found {}-bit with {} channel(s)",
            h.bits_per_channel, h.channels
        ))
    } else if h.width < 2 || h.height < 2 || h.width % 2 == 1 || h.height % 2 == 1 {
        Some(format!(
            "raw Bayer image is {}×{}; a Bayer mosaic needs an even width and height of at least 2",
            h.width, h.height
        ))
    } else {
        None
    }
}

/// Bilinear demosaicing of a `width × height` mosaic (row-major, one sample per pixel) into RGB.
///
/// # Panics
/// If `raw` does not hold `width · height` samples (a programming error; [`load_bayer`] checks
/// files before calling this).
pub fn demosaic_bilinear(raw: &[u8], width: u32, height: u32, pattern: BayerPattern) -> RgbImage {
    let (w, h) = (width as usize, height as usize);
    assert_eq!(raw.len(), w * h, "mosaic size");
    let mut data = vec![0u8; 3 * w * h];
    for r in 0..h {
        for c in 0..w {
            let own = pattern.channel(r, c);
            let mut sum = [0u32; 3];
            let mut n = [0u32; 3];
            for dr in -1i64..=1 {
                for dc in -1i64..=1 {
                    let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                    if (dr, dc) == (0, 0) || rr < 0 || cc < 0 || rr >= h as i64 || cc >= w as i64 {
                        continue;
                    }
                    let (rr, cc) = (rr as usize, cc as usize);
                    let ch = pattern.channel(rr, cc);
                    // Green is interpolated from axial neighbours only (its diagonal neighbours
                    // are green only at green pixels, which need no green estimate).
                    if ch == 1 && dr != 0 && dc != 0 {
                        continue;
                    }
                    sum[ch] += raw[rr * w + cc] as u32;
                    n[ch] += 1;
                }
            }
            let px = &mut data[3 * (r * w + c)..3 * (r * w + c) + 3];
            for ch in 0..3 {
                px[ch] = if ch == own {
                    raw[r * w + c]
                } else {
                    // Round half up; every pixel of a mosaic of at least 2×2 has a neighbour of
                    // each other colour.
                    ((2 * sum[ch] + n[ch]) / (2 * n[ch].max(1))) as u8
                };
            }
        }
    }
    RgbImage { width, height, data }
}

/// Decodes a raw 8-bit single-channel Bayer PNG and demosaics it.
pub fn load_bayer(path: &Path, pattern: BayerPattern) -> Result<RgbImage, ImageError> {
    let img = super::decode::decode(path)?;
    let c = img.color();
    let header = ImageHeader {
        width: img.width(),
        height: img.height(),
        channels: c.channel_count(),
        bits_per_channel: (c.bits_per_pixel() / c.channel_count() as u16) as u8,
    };
    if let Some(reason) = raw_header_problem(&header) {
        return Err(ImageError::image(path, reason));
    }
    let gray = img.into_luma8();
    Ok(demosaic_bilinear(
        gray.as_raw(),
        header.width,
        header.height,
        pattern,
    ))
}
