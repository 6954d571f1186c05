//! Decoding image files into plain pixel buffers, within a pixel limit.
//!
//! Why a limit: a PNG of 20000×20000 grey compresses to 389 KB and decodes to 400 MB (1.6 GB
//! of resident memory was measured). Every decode here reads the image's size from its
//! header first and refuses one over [`DecodeLimits::max_pixels`] before any pixel buffer is
//! allocated: 40 megapixels by default, far above any camera frame (a 4K frame is 8.3) and far
//! below a bomb. [`rgb_from_bytes_limited`] takes the limit as an argument (the service's own); file
//! decoding (datasets, `vidloc predict`) and [`rgb_from_bytes`] use the process-wide limit of
//! [`DecodeLimits::process`], which a command sets once at start-up
//! ([`DecodeLimits::set_for_process`]; the default until then).

use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use ::image::{DynamicImage, ImageDecoder, ImageReader};

use crate::ImageError;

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

/// How large an image may be decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeLimits {
    /// Width × height at most; larger images are refused from their header.
    pub max_pixels: u64,
}

impl DecodeLimits {
    /// The default [`DecodeLimits::max_pixels`]: 40 megapixels.
    pub const DEFAULT_MAX_PIXELS: u64 = 40_000_000;

    /// The limits of file decoding and [`rgb_from_bytes`] in this process (the default until
    /// [`DecodeLimits::set_for_process`] is called).
    pub fn process() -> DecodeLimits {
        DecodeLimits {
            max_pixels: FILE_MAX_PIXELS.load(Ordering::Relaxed),
        }
    }

    /// Makes `self` the limits of every later file decode and [`rgb_from_bytes`] in this process.
    pub fn set_for_process(self) {
        FILE_MAX_PIXELS.store(self.max_pixels, Ordering::Relaxed);
    }

    /// Why an image of `width × height` is refused, if it is.
    fn refuse(&self, width: u32, height: u32) -> Option<DecodeError> {
        let pixels = u64::from(width) * u64::from(height);
        (pixels > self.max_pixels).then_some(DecodeError::OverLimit {
            width,
            height,
            max_pixels: self.max_pixels,
        })
    }
}

impl Default for DecodeLimits {
    fn default() -> Self {
        DecodeLimits {
            max_pixels: DecodeLimits::DEFAULT_MAX_PIXELS,
        }
    }
}

static FILE_MAX_PIXELS: AtomicU64 = AtomicU64::new(DecodeLimits::DEFAULT_MAX_PIXELS);

/// Why encoded image bytes could not be decoded; the caller says where they came from (a file,
/// a stream frame, a request body).
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The bytes end before the image does (a PNG without IEND, a JPEG without EOI).
    #[error("{0}")]
    Incomplete(&'static str),
    /// The signature is no image format's.
    #[error("not a PNG or JPEG image")]
    NotPngOrJpeg,
    /// An image format other than the two accepted.
    #[error("a {0:?} image; expected PNG or JPEG")]
    OtherFormat(::image::ImageFormat),
    /// The header announces more pixels than allowed (nothing was allocated for them).
    #[error(
        "image of {width}x{height} pixels ({:.1} megapixels) is over the decoding limit of {:.1} megapixels ({max_pixels} pixels)",
        (u64::from(*width) * u64::from(*height)) as f64 / 1e6,
        *max_pixels as f64 / 1e6
    )]
    OverLimit {
        width: u32,
        height: u32,
        max_pixels: u64,
    },
    /// A depth image that is not 16-bit single-channel PNG.
    #[error("depth image is {0}; expected a 16-bit single-channel PNG")]
    NotDepth(String),
    /// The decoder failed.
    #[error("cannot decode image: {0}")]
    Image(#[from] ::image::ImageError),
}

/// Decodes `reader` (its format known) after checking the header's size against `limits`.
fn decode_limited<R: std::io::BufRead + std::io::Seek>(
    reader: ImageReader<R>,
    limits: DecodeLimits,
) -> Result<DynamicImage, DecodeError> {
    let decoder = reader.into_decoder()?;
    let (width, height) = decoder.dimensions();
    if let Some(refused) = limits.refuse(width, height) {
        return Err(refused);
    }
    Ok(DynamicImage::from_decoder(decoder)?)
}

fn reader(path: &Path) -> Result<ImageReader<std::io::BufReader<std::fs::File>>, ImageError> {
    let reader = ImageReader::open(path).map_err(|e| ImageError::io(path, e))?;
    reader.with_guessed_format().map_err(|e| ImageError::io(path, e))
}

/// The header of an image file (size, channels, bit depth); decodes no pixels.
pub fn image_header(path: &Path) -> Result<ImageHeader, ImageError> {
    let decoder = reader(path)?
        .into_decoder()
        .map_err(|e| ImageError::image(path, format!("cannot decode image: {e}")))?;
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
pub fn image_size(path: &Path) -> Result<(u32, u32), ImageError> {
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
fn read_complete(path: &Path) -> Result<Vec<u8>, ImageError> {
    let bytes = std::fs::read(path).map_err(|e| ImageError::io(path, e))?;
    match incomplete(&bytes) {
        Some(reason) => Err(ImageError::image(path, reason.to_string())),
        None => Ok(bytes),
    }
}

/// Checks that the image file is complete (see [`incomplete`]) and returns its header: what
/// `vidloc dataset check` runs on every image.
pub fn verify_image(path: &Path) -> Result<ImageHeader, ImageError> {
    read_complete(path)?;
    image_header(path)
}

/// Decodes an image file within [`DecodeLimits::process`].
pub(super) fn decode(path: &Path) -> Result<DynamicImage, ImageError> {
    let bytes = read_complete(path)?;
    let reader = ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| ImageError::io(path, e))?;
    decode_limited(reader, DecodeLimits::process()).map_err(|e| ImageError::image(path, e.to_string()))
}

/// Decodes a colour image (PNG or JPEG, any channel layout) into 8-bit RGB, as it is (a raw
/// camera mosaic too: [`super::load_rgb`] is the loader that demosaics those).
pub(super) fn load_plain_rgb(path: &Path) -> Result<RgbImage, ImageError> {
    let img = decode(path)?.into_rgb8();
    Ok(RgbImage {
        width: img.width(),
        height: img.height(),
        data: img.into_raw(),
    })
}

/// Decodes a 16-bit millimetre depth PNG (7-Scenes, synthetic) into metres.
pub fn load_depth_m(path: &Path) -> Result<DepthImage, ImageError> {
    load_depth_scaled(path, 1000.0)
}

/// Decodes a 16-bit single-channel depth PNG whose samples are `units_per_metre` per metre
/// (1000 for 7-Scenes, 5000 for TUM RGB-D) into metres; 0 and 65535 become 0 (no reading).
pub fn load_depth_scaled(path: &Path, units_per_metre: f64) -> Result<DepthImage, ImageError> {
    luma16_metres(decode(path)?, units_per_metre).map_err(|what| {
        ImageError::image(
            path,
            format!("depth image is {what}, expected 16-bit single-channel depth"),
        )
    })
}

/// The metres of a decoded 16-bit single-channel image of `units_per_metre` per metre
/// ([`depth_from_units`]), or what the image is instead ("8-bit with 3 channel(s)"): the one
/// depth check of files and of bytes in memory.
fn luma16_metres(img: DynamicImage, units_per_metre: f64) -> Result<DepthImage, String> {
    match img {
        DynamicImage::ImageLuma16(img) => {
            let (width, height) = img.dimensions();
            Ok(depth_from_units(width, height, img.into_raw(), units_per_metre))
        }
        other => {
            let c = other.color();
            Err(format!(
                "{}-bit with {} channel(s)",
                c.bits_per_pixel() / c.channel_count() as u16,
                c.channel_count()
            ))
        }
    }
}

/// A depth map in metres from 16-bit samples of `units_per_metre` per metre, row-major; 0 and
/// 65535 become 0 (no reading). The one conversion of depth PNGs and of depth arrays handed over
/// in memory (the Python bindings), so both give the same metres.
///
/// Each sample's metres are `(v as f64 / units_per_metre) as f32`, read from a table of all
/// 65 536 values built once per thread and scale: a 640×480 map then converts in about a fifth
/// of the time of dividing every sample (a division per sample was 0.4 ms of the Python
/// binding's 0.6 ms per RGB-D frame), with the same bits.
pub fn depth_from_units(
    width: u32,
    height: u32,
    samples: impl IntoIterator<Item = u16>,
    units_per_metre: f64,
) -> DepthImage {
    let data = with_depth_table(units_per_metre, |table| {
        samples.into_iter().map(|v| table[usize::from(v)]).collect()
    });
    DepthImage { width, height, data }
}

/// The metres of one sample (0 for no reading).
fn metres_of(v: u16, units_per_metre: f64) -> f32 {
    if v == 0 || v == NO_READING {
        0.0
    } else {
        (v as f64 / units_per_metre) as f32
    }
}

/// Runs `f` with this thread's table of [`metres_of`] for every `u16` at `units_per_metre`
/// (rebuilt when the scale changes: a process reads one or two scales).
fn with_depth_table<T>(units_per_metre: f64, f: impl FnOnce(&[f32]) -> T) -> T {
    thread_local! {
        static TABLE: std::cell::RefCell<(u64, Vec<f32>)> = const { std::cell::RefCell::new((0, Vec::new())) };
    }
    TABLE.with_borrow_mut(|(scale, table)| {
        if table.is_empty() || *scale != units_per_metre.to_bits() {
            *table = (0..=u16::MAX).map(|v| metres_of(v, units_per_metre)).collect();
            *scale = units_per_metre.to_bits();
        }
        f(table)
    })
}

/// Decodes an encoded colour image held in memory (PNG or JPEG, by its signature) into 8-bit
/// RGB, within [`DecodeLimits::process`] (the default, 40 megapixels, unless the process set
/// another); the error says why, for the caller to prefix with
/// where the bytes came from.
pub fn rgb_from_bytes(bytes: &[u8]) -> Result<RgbImage, DecodeError> {
    rgb_from_bytes_limited(bytes, DecodeLimits::process())
}

/// [`rgb_from_bytes`] within `limits`: an image larger than `limits.max_pixels` is refused from
/// its header, before its pixels are decoded.
pub fn rgb_from_bytes_limited(bytes: &[u8], limits: DecodeLimits) -> Result<RgbImage, DecodeError> {
    let format = complete_format(bytes)?;
    if !matches!(format, ::image::ImageFormat::Png | ::image::ImageFormat::Jpeg) {
        return Err(DecodeError::OtherFormat(format));
    }
    let img = decode_limited(
        ImageReader::with_format(std::io::Cursor::new(bytes), format),
        limits,
    )?
    .into_rgb8();
    Ok(RgbImage {
        width: img.width(),
        height: img.height(),
        data: img.into_raw(),
    })
}

/// Decodes an encoded 16-bit single-channel depth PNG held in memory whose samples are
/// `units_per_metre` per metre into metres ([`depth_from_units`]), within `limits`.
pub fn depth_from_bytes_limited(
    bytes: &[u8],
    units_per_metre: f64,
    limits: DecodeLimits,
) -> Result<DepthImage, DecodeError> {
    let format = complete_format(bytes)?;
    if format != ::image::ImageFormat::Png {
        return Err(DecodeError::NotDepth(format!("a {format:?} image")));
    }
    let img = decode_limited(
        ImageReader::with_format(std::io::Cursor::new(bytes), format),
        limits,
    )?;
    luma16_metres(img, units_per_metre).map_err(DecodeError::NotDepth)
}

/// The format of encoded bytes held in memory, once they are known to be whole ([`incomplete`]).
fn complete_format(bytes: &[u8]) -> Result<::image::ImageFormat, DecodeError> {
    if let Some(reason) = incomplete(bytes) {
        return Err(DecodeError::Incomplete(reason));
    }
    ::image::guess_format(bytes).map_err(|_| DecodeError::NotPngOrJpeg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::load_rgb;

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

    /// CRC-32 of PNG chunks (ISO 3309), bit by bit: the test's only use.
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= u32::from(b);
            for _ in 0..8 {
                crc = if crc & 1 == 1 {
                    0xEDB8_8320 ^ (crc >> 1)
                } else {
                    crc >> 1
                };
            }
        }
        !crc
    }

    fn chunk(kind: &[u8; 4], data: &[u8]) -> Vec<u8> {
        let body = [&kind[..], data].concat();
        [
            &(data.len() as u32).to_be_bytes()[..],
            &body,
            &crc32(&body).to_be_bytes(),
        ]
        .concat()
    }

    /// A PNG whose header declares `width × height` 8-bit grey pixels, with one tiny IDAT (the
    /// start of a zlib stream of zeros): a decompression bomb's header without its 389 KB.
    fn bomb(width: u32, height: u32) -> Vec<u8> {
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&width.to_be_bytes());
        ihdr.extend_from_slice(&height.to_be_bytes());
        ihdr.extend_from_slice(&[8, 0, 0, 0, 0]);
        [
            &PNG_SIGNATURE[..],
            &chunk(b"IHDR", &ihdr),
            &chunk(b"IDAT", &[0x78, 0x9c, 0x63, 0x00, 0x00]),
            &PNG_IEND,
        ]
        .concat()
    }

    #[test]
    fn the_depth_table_gives_the_bits_of_a_division_per_sample() {
        for units in [1000.0, 5000.0, 1.0 / 0.2, 4000.0, 1000.0] {
            let all: Vec<u16> = (0..=u16::MAX).collect();
            let d = depth_from_units(256, 256, all.iter().copied(), units);
            for (&v, &m) in all.iter().zip(&d.data) {
                let expected = if v == 0 || v == NO_READING {
                    0.0
                } else {
                    (v as f64 / units) as f32
                };
                assert_eq!(m.to_bits(), expected.to_bits(), "{v} at {units}");
            }
        }
    }

    #[test]
    fn a_decompression_bomb_is_refused_from_its_header() {
        let bytes = bomb(20_000, 20_000);
        let started = std::time::Instant::now();
        let e = rgb_from_bytes(&bytes).unwrap_err();
        assert!(
            started.elapsed() < std::time::Duration::from_millis(50),
            "{:?}",
            started.elapsed()
        );
        assert_eq!(
            e.to_string(),
            "image of 20000x20000 pixels (400.0 megapixels) is over the decoding limit of 40.0 megapixels (40000000 pixels)"
        );
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bomb.png");
        std::fs::write(&path, &bytes).unwrap();
        let started = std::time::Instant::now();
        for e in [load_rgb(&path).unwrap_err(), load_depth_m(&path).unwrap_err()] {
            let msg = e.to_string();
            assert!(
                msg.contains("bomb.png: image of 20000x20000") && msg.contains("limit of 40.0"),
                "{msg}"
            );
        }
        assert!(started.elapsed() < std::time::Duration::from_millis(50));
    }

    #[test]
    fn the_limit_is_configurable_and_a_frame_under_it_decodes() {
        let png = encoded(::image::ImageFormat::Png); // 32×24 = 768 pixels
        let jpeg = encoded(::image::ImageFormat::Jpeg);
        for bytes in [&png, &jpeg] {
            let tight = DecodeLimits { max_pixels: 767 };
            let e = rgb_from_bytes_limited(bytes, tight).unwrap_err().to_string();
            assert!(e.contains("32x24") && e.contains("(767 pixels)"), "{e}");
            let exact = DecodeLimits { max_pixels: 768 };
            assert_eq!(rgb_from_bytes_limited(bytes, exact).unwrap().width, 32);
            assert_eq!(rgb_from_bytes(bytes).unwrap().height, 24);
        }
        assert_eq!(DecodeLimits::process(), DecodeLimits::default());
    }

    #[test]
    fn jpeg_zero_padding_after_the_end_marker_is_accepted() {
        let mut bytes = encoded(::image::ImageFormat::Jpeg);
        bytes.extend_from_slice(&[0, 0, 0]);
        assert_eq!(incomplete(&bytes), None);
    }
}
