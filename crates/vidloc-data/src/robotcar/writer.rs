//! Writers of the RobotCar formats, used by the synthetic generator (`vidloc synth --scene
//! street`). Every write is atomic; the files are what the reader in this module reads.

use std::path::Path;

use super::euler::xyzrpy_from_se3;
use super::tables::{INS_COLUMNS, VO_COLUMNS};
use crate::DataError;
use crate::atomic::{Commit, write_atomic};
use crate::csv_file::write_csv;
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
    let header: Vec<&str> = INS_HEADER.split(',').collect();
    let fields = rows.iter().map(|r| {
        let [n, e, d, roll, pitch, yaw] = xyzrpy_from_se3(&r.pose);
        let [lat, lon, alt] = r.lat_lon_alt;
        let [vn, ve, vd] = r.velocity;
        vec![
            r.t_us.to_string(),
            "INS_SOLUTION_GOOD".into(),
            format!("{lat:.9}"),
            format!("{lon:.9}"),
            format!("{alt:.6}"),
            format!("{n:.6}"),
            format!("{e:.6}"),
            format!("{d:.6}"),
            utm_zone.into(),
            format!("{vn:.6}"),
            format!("{ve:.6}"),
            format!("{vd:.6}"),
            format!("{roll:.9}"),
            format!("{pitch:.9}"),
            format!("{yaw:.9}"),
        ]
    });
    write_csv(path, &header, fields)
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
    let header: Vec<&str> = VO_HEADER.split(',').collect();
    let fields = rows.iter().map(|r| {
        let [x, y, z, roll, pitch, yaw] = xyzrpy_from_se3(&r.motion);
        vec![
            r.source_us.to_string(),
            r.destination_us.to_string(),
            format!("{x:.9}"),
            format!("{y:.9}"),
            format!("{z:.9}"),
            format!("{roll:.12}"),
            format!("{pitch:.12}"),
            format!("{yaw:.12}"),
        ]
    });
    write_csv(path, &header, fields)
}
