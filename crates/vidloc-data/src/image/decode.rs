//! Decoding image files into plain pixel buffers.

use std::path::Path;

use ::image::{DynamicImage, ImageDecoder, ImageReader};

use super::bayer::{BayerPattern, load_bayer};
use crate::DataError;

/// Largest depth sample meaning a reading; 65535 and 0 mean "no reading".
const NO_READING: u16 = 65535;

/// An 8-bit RGB image, row-major, interleaved (`H×W×3`).
#[derive(Debug, Clone, PartialEq)]
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

/// A depth map in metres, row-major (`H×W`); 0 marks pixels without a reading.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    pub width: u32,
    pub height: u32,
    pub data: Vec<f32>,
}

impl DepthImage {
    /// 1 where the pixel has a reading, 0 where not (`H×W`).
    pub fn mask(&self) -> Vec<u8> {
        self.data.iter().map(|&d| u8::from(d > 0.0)).collect()
    }
}

/// What an image file's header says, read without decoding the pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageHeader {
    pub width: u32,
    pub height: u32,
    /// Channels per pixel (1 grey, 3 RGB, …).
    pub channels: u8,
    /// Bits per channel (8 or 16).
    pub bits_per_channel: u8,
}

fn reader(path: &Path) -> Result<ImageReader<std::io::BufReader<std::fs::File>>, DataError> {
    let reader = ImageReader::open(path).map_err(|e| DataError::io(path, e))?;
    reader.with_guessed_format().map_err(|e| DataError::io(path, e))
}

/// The header of an image file (size, channels, bit depth); decodes no pixels.
pub fn image_header(path: &Path) -> Result<ImageHeader, DataError> {
    let decoder = reader(path)?
        .into_decoder()
        .map_err(|e| DataError::image(path, format!("cannot decode image: {e}")))?;
    let (width, height) = decoder.dimensions();
    let color = decoder.color_type();
    let channels = color.channel_count();
    Ok(ImageHeader {
        width,
        height,
        channels,
        bits_per_channel: (color.bits_per_pixel() / channels as u16) as u8,
    })
}

/// Width and height of an image file, from its header.
pub fn image_size(path: &Path) -> Result<(u32, u32), DataError> {
    image_header(path).map(|h| (h.width, h.height))
}

pub(super) fn decode(path: &Path) -> Result<DynamicImage, DataError> {
    reader(path)?
        .decode()
        .map_err(|e| DataError::image(path, format!("cannot decode image: {e}")))
}

/// Decodes a colour image (PNG or JPEG, any channel layout) into 8-bit RGB. A raw image of a
/// RobotCar camera (recognised by its directory, see [`super::bayer`]) is demosaiced.
pub fn load_rgb(path: &Path) -> Result<RgbImage, DataError> {
    if let Some(pattern) = BayerPattern::of_robotcar_path(path) {
        return load_bayer(path, pattern);
    }
    let img = decode(path)?.into_rgb8();
    Ok(RgbImage {
        width: img.width(),
        height: img.height(),
        data: img.into_raw(),
    })
}

/// Decodes a 16-bit millimetre depth PNG (7-Scenes, synthetic) into metres.
pub fn load_depth_m(path: &Path) -> Result<DepthImage, DataError> {
    load_depth_scaled(path, 1000.0)
}

/// Decodes a 16-bit single-channel depth PNG whose samples are `units_per_metre` per metre
/// (1000 for 7-Scenes, 5000 for TUM RGB-D) into metres; 0 and 65535 become 0 (no reading).
pub fn load_depth_scaled(path: &Path, units_per_metre: f64) -> Result<DepthImage, DataError> {
    let img = match decode(path)? {
        DynamicImage::ImageLuma16(img) => img,
        other => {
            let c = other.color();
            return Err(DataError::image(
                path,
                format!(
                    "depth image is {}-bit with {} channel(s), expected 16-bit single-channel depth",
                    c.bits_per_pixel() / c.channel_count() as u16,
                    c.channel_count()
                ),
            ));
        }
    };
    let (width, height) = img.dimensions();
    let data = img
        .into_raw()
        .into_iter()
        .map(|v| {
            if v == 0 || v == NO_READING {
                0.0
            } else {
                (v as f64 / units_per_metre) as f32
            }
        })
        .collect();
    Ok(DepthImage { width, height, data })
}
