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

/// PNG's last chunk: length 0, `IEND`, its CRC.
const PNG_IEND: [u8; 12] = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// Why `bytes` are not a complete PNG or JPEG file, if they are not. Decoders are lenient about a
/// missing end (the JPEG decoder fills the missing part of the image with grey), so a truncated
/// file would otherwise be decoded into a plausible-looking image and used silently: a PNG must
/// end with its `IEND` chunk, a JPEG with its end-of-image marker (trailing zero padding allowed).
fn incomplete(bytes: &[u8]) -> Option<&'static str> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        (!bytes.ends_with(&PNG_IEND))
            .then_some("truncated or corrupt PNG: the file does not end with the IEND chunk")
    } else if bytes.starts_with(&[0xFF, 0xD8]) {
        let end = bytes.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
        (!bytes[..end].ends_with(&[0xFF, 0xD9]))
            .then_some("truncated or corrupt JPEG: the file does not end with the end-of-image marker")
    } else {
        None
    }
}

/// Reads `path` whole and refuses an incomplete PNG or JPEG (see [`incomplete`]).
fn read_complete(path: &Path) -> Result<Vec<u8>, DataError> {
    let bytes = std::fs::read(path).map_err(|e| DataError::io(path, e))?;
    match incomplete(&bytes) {
        Some(reason) => Err(DataError::image(path, reason.to_string())),
        None => Ok(bytes),
    }
}

/// Checks that the image file is complete (see [`incomplete`]) and returns its header: what
/// `vidloc dataset check` runs on every image.
pub fn verify_image(path: &Path) -> Result<ImageHeader, DataError> {
    read_complete(path)?;
    image_header(path)
}

pub(super) fn decode(path: &Path) -> Result<DynamicImage, DataError> {
    let bytes = read_complete(path)?;
    ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| DataError::io(path, e))?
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

#[cfg(test)]
mod tests {
    use super::*;

    fn encoded(format: ::image::ImageFormat) -> Vec<u8> {
        let img =
            ::image::RgbImage::from_fn(32, 24, |x, y| ::image::Rgb([(x * 7) as u8, (y * 9) as u8, 128]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, format).unwrap();
        bytes.into_inner()
    }

    fn check_truncation(name: &str, format: ::image::ImageFormat, what: &str) {
        let dir = tempfile::tempdir().unwrap();
        let bytes = encoded(format);
        let whole = dir.path().join(format!("whole.{name}"));
        std::fs::write(&whole, &bytes).unwrap();
        assert_eq!(load_rgb(&whole).unwrap().width, 32);
        assert!(verify_image(&whole).is_ok());
        let cut = dir.path().join(format!("cut.{name}"));
        std::fs::write(&cut, &bytes[..bytes.len().min(500).min(bytes.len() - 3)]).unwrap();
        for e in [load_rgb(&cut).unwrap_err(), verify_image(&cut).unwrap_err()] {
            let msg = e.to_string();
            assert!(msg.contains("cut.") && msg.contains(what), "{msg}");
        }
    }

    #[test]
    fn a_truncated_jpeg_is_an_error_naming_the_file() {
        check_truncation("jpg", ::image::ImageFormat::Jpeg, "truncated or corrupt JPEG");
    }

    #[test]
    fn a_truncated_png_is_an_error_naming_the_file() {
        check_truncation("png", ::image::ImageFormat::Png, "truncated or corrupt PNG");
    }

    #[test]
    fn a_truncated_depth_png_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let img = ::image::ImageBuffer::<::image::Luma<u16>, _>::from_fn(16, 8, |x, _| {
            ::image::Luma([1000 + x as u16])
        });
        let path = dir.path().join("depth.png");
        img.save(&path).unwrap();
        assert!(load_depth_m(&path).is_ok());
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 12]).unwrap();
        assert!(
            load_depth_m(&path)
                .unwrap_err()
                .to_string()
                .contains("truncated or corrupt PNG")
        );
    }

    #[test]
    fn jpeg_zero_padding_after_the_end_marker_is_accepted() {
        let mut bytes = encoded(::image::ImageFormat::Jpeg);
        bytes.extend_from_slice(&[0, 0, 0]);
        assert_eq!(incomplete(&bytes), None);
    }
}
