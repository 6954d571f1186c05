//! Writers of the RobotCar formats, used by the synthetic generator (`vidloc synth --scene
//! street`). Every write is atomic; the files are what the reader in this module reads.

use std::path::Path;

use super::euler::xyzrpy_from_se3;
use super::tables::{INS_COLUMNS, VO_COLUMNS};
use crate::DataError;
use crate::atomic::{Commit, write_atomic};
use crate::sevenscenes::write_png;
use vidloc_geometry::Pose;

/// The header of `gps/ins.csv`, as in the dataset.
pub const INS_HEADER: &str = "timestamp,ins_status,latitude,longitude,altitude,northing,easting,down,utm_zone,\
velocity_north,velocity_east,velocity_down,roll,pitch,yaw";
/// The header of `vo/vo.csv`, as in the dataset.
pub const VO_HEADER: &str = "source_timestamp,destination_timestamp,x,y,z,roll,pitch,yaw";

/// `<timestamp>.png`, the name of a camera image.
pub fn image_file_name(t_us: i64) -> String {
    format!("{t_us}.png")
}

/// Writes a raw 8-bit single-channel image (a Bayer mosaic) as a PNG.
pub fn write_bayer_png(path: &Path, width: u32, height: u32, raw: &[u8]) -> Result<(), DataError> {
    write_bayer_png_committed(path, width, height, raw, Commit::Atomic)
}

/// [`write_bayer_png`], committed as `commit` says (see [`crate::atomic`]).
pub fn write_bayer_png_committed(
    path: &Path,
    width: u32,
    height: u32,
    raw: &[u8],
    commit: Commit,
) -> Result<(), DataError> {
    if raw.len() != width as usize * height as usize {
        return Err(DataError::image(
            path,
            format!(
                "refusing to write: {} samples given for a {width}×{height} mosaic",
                raw.len()
            ),
        ));
    }
    write_png(path, raw, width, height, ::image::ExtendedColorType::L8, commit)
}

/// Writes a camera's `.timestamps` file: `timestamp chunk` per line.
pub fn write_image_timestamps(path: &Path, stamps_us: &[i64], chunk: u32) -> Result<(), DataError> {
    write_atomic(path, |w| {
        for t in stamps_us {
            writeln!(w, "{t} {chunk}")?;
        }
        Ok(())
    })
}

/// One line of `gps/ins.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InsRow {
    pub t_us: i64,
    /// Vehicle pose: translation `northing, easting, down` (metres), rotation of the vehicle axes
    /// (x forward, y right, z down) in north-east-down.
    pub pose: Pose,
    /// `velocity_north, velocity_east, velocity_down`, m/s.
    pub velocity: [f64; 3],
    /// Latitude and longitude in degrees, altitude in metres (the reader ignores them).
    pub lat_lon_alt: [f64; 3],
}

/// Writes `gps/ins.csv` (status `INS_SOLUTION_GOOD`, the given UTM zone).
pub fn write_ins_csv(path: &Path, rows: &[InsRow], utm_zone: &str) -> Result<(), DataError> {
    debug_assert!(INS_COLUMNS.iter().all(|c| INS_HEADER.split(',').any(|h| h == *c)));
    write_atomic(path, |w| {
        writeln!(w, "{INS_HEADER}")?;
        for r in rows {
            let [n, e, d, roll, pitch, yaw] = xyzrpy_from_se3(&r.pose);
            let [lat, lon, alt] = r.lat_lon_alt;
            let [vn, ve, vd] = r.velocity;
            writeln!(
                w,
                "{},INS_SOLUTION_GOOD,{lat:.9},{lon:.9},{alt:.6},{n:.6},{e:.6},{d:.6},{utm_zone},{vn:.6},{ve:.6},{vd:.6},{roll:.9},{pitch:.9},{yaw:.9}",
                r.t_us
            )?;
        }
        Ok(())
    })
}

/// One line of `vo/vo.csv`: the pose of the camera at `source_us` in its frame at
/// `destination_us` (the earlier time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoRow {
    pub source_us: i64,
    pub destination_us: i64,
    pub motion: Pose,
}

/// Writes `vo/vo.csv`.
pub fn write_vo_csv(path: &Path, rows: &[VoRow]) -> Result<(), DataError> {
    debug_assert_eq!(VO_HEADER.split(',').collect::<Vec<_>>(), VO_COLUMNS);
    write_atomic(path, |w| {
        writeln!(w, "{VO_HEADER}")?;
        for r in rows {
            let [x, y, z, roll, pitch, yaw] = xyzrpy_from_se3(&r.motion);
            writeln!(
                w,
                "{},{},{x:.9},{y:.9},{z:.9},{roll:.12},{pitch:.12},{yaw:.12}",
                r.source_us, r.destination_us
            )?;
        }
        Ok(())
    })
}
