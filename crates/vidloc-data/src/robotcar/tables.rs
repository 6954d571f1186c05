//! The text files of a traversal: camera `.timestamps`, `gps/ins.csv` and `vo/vo.csv`.
//!
//! Both CSV files have a header line naming their columns; columns are found by name (so extra
//! columns or another order are fine) and a missing one is an error on line 1. Timestamps are
//! integer microseconds (UNIX time) and must increase strictly from line to line.

use std::path::Path;

use vidloc_geometry::Pose;

use super::euler::se3_from_xyzrpy;
use crate::DataError;
use crate::text::{content_lines, parse_finite, read_to_string};

/// A pose at a time, from line `line` of its file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StampedPose {
    /// Microseconds.
    pub t_us: i64,
    pub pose: Pose,
    /// 1-based line of the file it came from.
    pub line: usize,
}

/// One line of a camera's `.timestamps` file: `timestamp chunk`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageStamp {
    /// Microseconds; the image is `<camera dir>/<t_us>.png`.
    pub t_us: i64,
    /// 1-based line.
    pub line: usize,
}

/// Columns of `gps/ins.csv` the reader needs (the file has more: status, latitude, longitude,
/// altitude, UTM zone, velocities).
pub const INS_COLUMNS: [&str; 7] = ["timestamp", "northing", "easting", "down", "roll", "pitch", "yaw"];
/// Columns of `vo/vo.csv`.
pub const VO_COLUMNS: [&str; 8] = [
    "source_timestamp",
    "destination_timestamp",
    "x",
    "y",
    "z",
    "roll",
    "pitch",
    "yaw",
];

fn parse_timestamp(path: &Path, line: usize, field: &str) -> Result<i64, DataError> {
    field.trim().parse::<i64>().map_err(|_| {
        DataError::line(
            path,
            line,
            format!("timestamp '{field}' is not an integer number of microseconds"),
        )
    })
}

fn check_increasing(path: &Path, line: usize, prev: Option<i64>, t: i64) -> Result<(), DataError> {
    match prev {
        Some(p) if t <= p => Err(DataError::line(
            path,
            line,
            format!("timestamp {t} is not after the previous one ({p}): timestamps must increase"),
        )),
        _ => Ok(()),
    }
}

/// Reads a camera's `.timestamps` file (`timestamp chunk` per line).
pub fn read_image_timestamps(path: &Path) -> Result<Vec<ImageStamp>, DataError> {
    let text = read_to_string(path)?;
    let mut out: Vec<ImageStamp> = Vec::new();
    for (line, content) in content_lines(&text, false) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 2 {
            return Err(DataError::line(
                path,
                line,
                format!("expected 2 fields (timestamp chunk), found {}", fields.len()),
            ));
        }
        let t_us = parse_timestamp(path, line, fields[0])?;
        check_increasing(path, line, out.last().map(|s| s.t_us), t_us)?;
        out.push(ImageStamp { t_us, line });
    }
    if out.is_empty() {
        return Err(DataError::file(path, "no image timestamps"));
    }
    Ok(out)
}

/// A CSV file's data lines split into fields, with the header's column indices of `wanted`.
struct Table<'a> {
    columns: Vec<usize>,
    width: usize,
    rows: Vec<(usize, Vec<&'a str>)>,
}

fn read_table<'a>(path: &Path, text: &'a str, wanted: &[&str]) -> Result<Table<'a>, DataError> {
    let mut lines = content_lines(text, false);
    let Some((hline, header)) = lines.next() else {
        return Err(DataError::file(path, "empty file (expected a header line)"));
    };
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let missing: Vec<&str> = wanted.iter().copied().filter(|w| !names.contains(w)).collect();
    if !missing.is_empty() {
        return Err(DataError::line(
            path,
            hline,
            format!("header lacks column(s) {}", missing.join(", ")),
        ));
    }
    let columns = wanted
        .iter()
        .map(|w| names.iter().position(|n| n == w).expect("checked above"))
        .collect();
    let width = names.len();
    let mut rows = Vec::new();
    for (line, content) in lines {
        let fields: Vec<&str> = content.split(',').map(str::trim).collect();
        if fields.len() != width {
            return Err(DataError::line(
                path,
                line,
                format!("expected {width} fields as in the header, found {}", fields.len()),
            ));
        }
        rows.push((line, fields));
    }
    if rows.is_empty() {
        return Err(DataError::file(path, "no data lines after the header"));
    }
    Ok(Table { columns, width, rows })
}

impl Table<'_> {
    /// The wanted numeric columns `from..` of a row, as finite numbers.
    fn numbers<const N: usize>(
        &self,
        path: &Path,
        line: usize,
        fields: &[&str],
        from: usize,
    ) -> Result<[f64; N], DataError> {
        debug_assert_eq!(fields.len(), self.width);
        let mut v = [0.0; N];
        for (k, slot) in v.iter_mut().enumerate() {
            let field = fields[self.columns[from + k]];
            *slot = parse_finite(path, line, field, "value")?;
        }
        Ok(v)
    }
}

/// Reads `gps/ins.csv`: per line the vehicle pose `northing, easting, down, roll, pitch, yaw` in
/// the SDK convention (not yet moved to a local origin).
pub fn read_ins(path: &Path) -> Result<Vec<StampedPose>, DataError> {
    let text = read_to_string(path)?;
    let table = read_table(path, &text, &INS_COLUMNS)?;
    let mut out: Vec<StampedPose> = Vec::with_capacity(table.rows.len());
    for (line, fields) in &table.rows {
        let t_us = parse_timestamp(path, *line, fields[table.columns[0]])?;
        check_increasing(path, *line, out.last().map(|s| s.t_us), t_us)?;
        let v: [f64; 6] = table.numbers(path, *line, fields, 1)?;
        out.push(StampedPose {
            t_us,
            pose: se3_from_xyzrpy(v),
            line: *line,
        });
    }
    Ok(out)
}

/// Reads `vo/vo.csv` and chains its relative motions into poses relative to the first frame.
///
/// Each line is the motion between two consecutive stereo frames: the pose of the frame at
/// `source_timestamp` (the later one) in the frame at `destination_timestamp` (the earlier one).
/// As in the SDK's `interpolate_vo_poses`, the pose at a line's source time is the previous pose
/// times that motion; the chain starts with the identity at the first line's destination time.
/// Every line must continue the chain (its destination is the previous line's source).
pub fn read_vo(path: &Path) -> Result<Vec<StampedPose>, DataError> {
    let text = read_to_string(path)?;
    let table = read_table(path, &text, &VO_COLUMNS)?;
    let mut out: Vec<StampedPose> = Vec::with_capacity(table.rows.len() + 1);
    for (line, fields) in &table.rows {
        let source = parse_timestamp(path, *line, fields[table.columns[0]])?;
        let destination = parse_timestamp(path, *line, fields[table.columns[1]])?;
        if destination >= source {
            return Err(DataError::line(
                path,
                *line,
                format!("destination timestamp {destination} is not before the source timestamp {source}"),
            ));
        }
        let prev = match out.last() {
            None => {
                out.push(StampedPose {
                    t_us: destination,
                    pose: Pose::IDENTITY,
                    line: *line,
                });
                out[0]
            }
            Some(p) => *p,
        };
        if destination != prev.t_us {
            return Err(DataError::line(
                path,
                *line,
                format!(
                    "destination timestamp {destination} does not continue the chain (the previous line's source is {})",
                    prev.t_us
                ),
            ));
        }
        let v: [f64; 6] = table.numbers(path, *line, fields, 2)?;
        out.push(StampedPose {
            t_us: source,
            pose: prev.pose.compose(&se3_from_xyzrpy(v)),
            line: *line,
        });
    }
    Ok(out)
}
