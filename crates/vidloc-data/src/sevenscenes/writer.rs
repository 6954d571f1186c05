//! Writers of the 7-Scenes formats, used by the synthetic generator. Every write is atomic,
//! except the `*_committed` forms with [`Commit::Staged`], for files inside a staging directory
//! that is synced and published as a whole (see [`crate::atomic`]).

use std::path::Path;

use ::image::ImageEncoder;
use ::image::codecs::png::PngEncoder;
use vidloc_geometry::CamToWorld;

use crate::DataError;
use crate::atomic::{Commit, write_atomic, write_committed_data};

/// Depth value meaning "no reading".
pub(crate) const NO_DEPTH_MM: u16 = 65535;

/// Writes a camera-to-world pose as 7-Scenes does: four rows of four values, `{:.7e}`,
/// tab separated.
pub fn write_pose_txt(path: &Path, pose: &CamToWorld) -> Result<(), DataError> {
    write_pose_txt_committed(path, pose, Commit::Atomic)
}

/// [`write_pose_txt`], committed as `commit` says.
pub fn write_pose_txt_committed(path: &Path, pose: &CamToWorld, commit: Commit) -> Result<(), DataError> {
    let m = pose.0.to_matrix4();
    let mut text = String::with_capacity(300);
    for row in m {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:.7e}")).collect();
        text.push_str(&cells.join("\t"));
        text.push('\n');
    }
    write_committed_data(path, commit, |w| w.write_all(text.as_bytes()))
}

/// Writes a depth map (metres, row-major `width × height`) as a 16-bit PNG in millimetres.
/// Zero, negative, non-finite and out-of-range (≥ 65.535 m) depths become 65535 (no reading).
pub fn write_depth_png_mm(path: &Path, width: u32, height: u32, depth_m: &[f32]) -> Result<(), DataError> {
    write_depth_png_mm_committed(path, width, height, depth_m, Commit::Atomic)
}

/// [`write_depth_png_mm`], committed as `commit` says.
pub fn write_depth_png_mm_committed(
    path: &Path,
    width: u32,
    height: u32,
    depth_m: &[f32],
    commit: Commit,
) -> Result<(), DataError> {
    write_depth_png(path, width, height, depth_m, 1000.0, NO_DEPTH_MM, commit).map(|_| ())
}

/// Writes a depth map (metres, row-major `width × height`) as a 16-bit PNG with
/// `units_per_metre` units per metre, committed as `commit` says. Zero, negative and non-finite
/// depths, and depths whose value would reach 65535 units (which readers take for "no reading"),
/// become `no_reading`; returns how many valid depths were out of that range (and so written as
/// `no_reading`).
pub fn write_depth_png(
    path: &Path,
    width: u32,
    height: u32,
    depth_m: &[f32],
    units_per_metre: f64,
    no_reading: u16,
    commit: Commit,
) -> Result<usize, DataError> {
    check_len(path, width, height, 1, depth_m.len())?;
    let mut bytes = Vec::with_capacity(depth_m.len() * 2);
    let mut out_of_range = 0;
    for &d in depth_m {
        let units = (d as f64 * units_per_metre).round();
        let v = if !(d.is_finite() && d > 0.0) {
            no_reading
        } else if units >= u16::MAX as f64 {
            out_of_range += 1;
            no_reading
        } else {
            (units as u16).max(1)
        };
        // PNG stores 16-bit samples big-endian; the encoder takes native-endian bytes.
        bytes.extend_from_slice(&v.to_ne_bytes());
    }
    write_png(
        path,
        &bytes,
        width,
        height,
        ::image::ExtendedColorType::L16,
        commit,
    )?;
    Ok(out_of_range)
}

/// Writes an 8-bit RGB image (row-major, interleaved `r g b`) as a PNG.
pub fn write_color_png(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<(), DataError> {
    write_color_png_committed(path, width, height, rgb, Commit::Atomic)
}

/// [`write_color_png`], committed as `commit` says.
pub fn write_color_png_committed(
    path: &Path,
    width: u32,
    height: u32,
    rgb: &[u8],
    commit: Commit,
) -> Result<(), DataError> {
    check_len(path, width, height, 3, rgb.len())?;
    write_png(path, rgb, width, height, ::image::ExtendedColorType::Rgb8, commit)
}

/// Writes a split file: one line `sequenceN` per number.
pub fn write_split_file(path: &Path, sequence_numbers: &[u32]) -> Result<(), DataError> {
    write_atomic(path, |w| {
        for n in sequence_numbers {
            writeln!(w, "sequence{n}")?;
        }
        Ok(())
    })
}

fn check_len(path: &Path, width: u32, height: u32, channels: usize, len: usize) -> Result<(), DataError> {
    let expected = width as usize * height as usize * channels;
    if len != expected {
        return Err(DataError::image(
            path,
            format!("refusing to write: {len} samples given for a {width}×{height}×{channels} image"),
        ));
    }
    Ok(())
}

/// Writes `bytes` (samples in `color`'s layout) as a PNG.
pub(crate) fn write_png(
    path: &Path,
    bytes: &[u8],
    width: u32,
    height: u32,
    color: ::image::ExtendedColorType,
    commit: Commit,
) -> Result<(), DataError> {
    write_committed_data(path, commit, |w| {
        PngEncoder::new(w)
            .write_image(bytes, width, height, color)
            .map_err(std::io::Error::other)
    })
}
