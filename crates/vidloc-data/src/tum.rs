//! TUM RGB-D benchmark layout. A sequence directory holds
//!
//! ```text
//! rgb.txt, depth.txt    "timestamp path" per line, '#' comments
//! groundtruth.txt       "timestamp tx ty tz qx qy qz qw" (camera-to-world), '#' comments
//! rgb/, depth/          the images (depth: 16-bit PNG, 5000 units per metre)
//! ```
//!
//! **Association.** Each colour frame takes the depth frame nearest in time if it is within the
//! tolerance (default 0.02 s), and a pose interpolated (linear + SLERP) between the two
//! ground-truth samples bracketing its timestamp, provided both lie within the tolerance (a sample
//! at exactly the same time is used as is). Colour frames that cannot be associated are left out
//! (as the benchmark's own `associate.py` does) and reported as notes; a sequence in which no
//! frame can be associated is an error naming the first colour frame's line.
//!
//! **Splits.** A root that is itself a sequence directory is one sequence in the test split. A
//! root whose subdirectories are sequence directories is a dataset of several sequences: if it
//! has `TrainSplit.txt` / `TestSplit.txt` listing subdirectory names one per line, those decide;
//! without split files every sequence is in the test split (TUM defines no training split).
//!
//! **Intrinsics.** The colour camera of a sequence is, in order: a `camera.txt` in the sequence
//! directory or in the root (one line `fx fy cx cy width height`, `#` comments); the calibrated
//! colour camera of the Kinect the name says (`freiburg1`/`fr1`, `freiburg2`/`fr2`,
//! `freiburg3`/`fr3` in the sequence or root directory name; values from the dataset's
//! documentation, <https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats>, distortion
//! not applied); otherwise the ROS default the documentation recommends
//! ([`Intrinsics::TUM_DEPTH`]). TUM's depth images are registered to the colour images (pixels
//! correspond 1:1), so the depth intrinsics — what the SCoRe Forest back-projects with — are the
//! same camera at the depth images' size. All sequences of a root must agree.

use std::path::{Path, PathBuf};

use rayon::prelude::*;
use vidloc_geometry::{CamToWorld, Pose, Quat};

use crate::dir_splits;
use crate::names::{dir_name, scene_name};
use crate::scan::{Scan, depth_intrinsics};
use crate::text::{content_lines, parse_all_finite, parse_finite, read_to_string};
use crate::{DataError, Frame, Intrinsics, Sequence, Split};

/// Colour camera of the Kinect of the Freiburg 1 sequences at 640×480 (TUM documentation).
pub const FREIBURG1_COLOR: Intrinsics = Intrinsics {
    fx: 517.3,
    fy: 516.5,
    cx: 318.6,
    cy: 255.3,
    width: 640,
    height: 480,
};
/// Freiburg 2 colour camera at 640×480 (TUM documentation).
pub const FREIBURG2_COLOR: Intrinsics = Intrinsics {
    fx: 520.9,
    fy: 521.0,
    cx: 325.1,
    cy: 249.7,
    width: 640,
    height: 480,
};
/// Freiburg 3 colour camera at 640×480 (TUM documentation; its images are undistorted).
pub const FREIBURG3_COLOR: Intrinsics = Intrinsics {
    fx: 535.4,
    fy: 539.2,
    cx: 320.1,
    cy: 247.6,
    width: 640,
    height: 480,
};
/// An explicit camera file, in a sequence directory or the root.
pub const CAMERA_TXT: &str = "camera.txt";

/// The documented colour camera of the Kinect a TUM name refers to (`freiburg2`, `fr2`, …).
pub fn camera_for_name(name: &str) -> Option<(Intrinsics, &'static str)> {
    let lower = name.to_ascii_lowercase();
    let cameras = [
        (FREIBURG1_COLOR, "freiburg1"),
        (FREIBURG2_COLOR, "freiburg2"),
        (FREIBURG3_COLOR, "freiburg3"),
    ];
    cameras.into_iter().find(|(_, label)| {
        let short = format!("fr{}", &label[8..]);
        lower.contains(label)
            || lower
                .split(|c: char| !c.is_ascii_alphanumeric())
                .any(|word| word == short)
    })
}

/// Reads a `camera.txt`: one line `fx fy cx cy width height`.
pub fn read_camera_txt(path: &Path) -> Result<Intrinsics, DataError> {
    let text = read_to_string(path)?;
    let mut lines = content_lines(&text, true);
    let (line, content) = lines
        .next()
        .ok_or_else(|| DataError::file(path, "empty; expected one line: fx fy cx cy width height"))?;
    let fields: Vec<&str> = content.split_whitespace().collect();
    if fields.len() != 6 {
        return Err(DataError::line(
            path,
            line,
            format!(
                "expected 6 fields (fx fy cx cy width height), found {}",
                fields.len()
            ),
        ));
    }
    let v = parse_all_finite(path, line, &fields, "camera value")?;
    let size = |x: f64, what: &str| {
        if x >= 1.0 && x.fract() == 0.0 && x <= u32::MAX as f64 {
            Ok(x as u32)
        } else {
            Err(DataError::line(
                path,
                line,
                format!("{what} {x} is not a positive whole number"),
            ))
        }
    };
    if v[0] <= 0.0 || v[1] <= 0.0 {
        return Err(DataError::line(path, line, "focal lengths must be positive"));
    }
    if let Some((extra, _)) = lines.next() {
        return Err(DataError::line(path, extra, "expected a single camera line"));
    }
    Ok(Intrinsics {
        fx: v[0],
        fy: v[1],
        cx: v[2],
        cy: v[3],
        width: size(v[4], "width")?,
        height: size(v[5], "height")?,
    })
}

/// The colour camera of the sequence in `dir` of root `root` (see the module documentation),
/// with where it came from.
pub fn sequence_camera(root: &Path, dir: &Path) -> Result<(Intrinsics, String), DataError> {
    for candidate in [dir.join(CAMERA_TXT), root.join(CAMERA_TXT)] {
        if candidate.is_file() {
            return Ok((read_camera_txt(&candidate)?, candidate.display().to_string()));
        }
    }
    for name in [dir_name(dir), scene_name(root)] {
        if let Some((k, label)) = camera_for_name(&name) {
            return Ok((k, format!("{label} colour camera (TUM documentation)")));
        }
    }
    Ok((Intrinsics::TUM_DEPTH, "ROS default (TUM documentation)".into()))
}

/// Default association tolerance, seconds.
pub const DEFAULT_TOLERANCE_S: f64 = 0.02;
/// Depth PNG units per metre.
pub const DEPTH_UNITS_PER_METRE: f64 = 5000.0;

/// Whether `dir` looks like one TUM sequence.
pub fn is_sequence_dir(dir: &Path) -> bool {
    dir.join("rgb.txt").is_file() && dir.join("groundtruth.txt").is_file()
}

/// The subdirectories of `root` that are TUM sequences, sorted by name.
pub(crate) fn sequence_subdirs(root: &Path) -> Vec<PathBuf> {
    dir_splits::sequence_subdirs(root, is_sequence_dir)
}

/// A `timestamp path` list entry.
struct Stamped {
    line: usize,
    t: f64,
    path: PathBuf,
}

fn read_file_list(dir: &Path, name: &str) -> Result<Vec<Stamped>, DataError> {
    let list = dir.join(name);
    let text = read_to_string(&list)?;
    let mut out = Vec::new();
    for (line, content) in content_lines(&text, true) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 2 {
            return Err(DataError::line(
                &list,
                line,
                format!("expected 2 fields (timestamp path), found {}", fields.len()),
            ));
        }
        let t = parse_finite(&list, line, fields[0], "timestamp")?;
        out.push(Stamped {
            line,
            t,
            path: dir.join(fields[1]),
        });
    }
    sort_by_time(&mut out, |s| s.t);
    Ok(out)
}

struct GroundTruth {
    t: f64,
    pose: Pose,
}

fn read_groundtruth(dir: &Path) -> Result<Vec<GroundTruth>, DataError> {
    let path = dir.join("groundtruth.txt");
    let text = read_to_string(&path)?;
    let mut out = Vec::new();
    for (line, content) in content_lines(&text, true) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != 8 {
            return Err(DataError::line(
                &path,
                line,
                format!(
                    "expected 8 fields (timestamp tx ty tz qx qy qz qw), found {}",
                    fields.len()
                ),
            ));
        }
        let v = parse_all_finite(&path, line, &fields, "ground-truth value")?;
        let q = Quat::from_xyzw(v[4], v[5], v[6], v[7])
            .map_err(|e| DataError::line(&path, line, format!("bad quaternion: {e}")))?;
        out.push(GroundTruth {
            t: v[0],
            pose: Pose::new(q, [v[1], v[2], v[3]]),
        });
    }
    if out.is_empty() {
        return Err(DataError::file(&path, "no ground-truth poses"));
    }
    sort_by_time(&mut out, |g| g.t);
    Ok(out)
}

fn sort_by_time<T>(v: &mut [T], t: impl Fn(&T) -> f64) {
    v.sort_by(|a, b| t(a).total_cmp(&t(b)));
}

/// Index of the first element with time ≥ `t`.
fn lower_bound<T>(v: &[T], t: f64, time: impl Fn(&T) -> f64) -> usize {
    v.partition_point(|x| time(x) < t)
}

/// The nearest depth frame within the tolerance, or the distance to the nearest one.
fn nearest_depth(depth: &[Stamped], t: f64, tol: f64) -> Result<&Stamped, f64> {
    let i = lower_bound(depth, t, |d| d.t);
    let best = [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|j| depth.get(j))
        .min_by(|a, b| (a.t - t).abs().total_cmp(&(b.t - t).abs()));
    match best {
        Some(d) if (d.t - t).abs() <= tol => Ok(d),
        Some(d) => Err((d.t - t).abs()),
        None => Err(f64::INFINITY),
    }
}

/// Why a colour frame has no ground-truth pose.
#[derive(Debug, thiserror::Error)]
enum NoGroundTruth {
    #[error("no ground truth on both sides of t = {0:.6} s")]
    OneSided(f64),
    #[error(
        "ground truth around t = {t:.6} s is {before:.3} s before and {after:.3} s after, more than the {tol} s tolerance"
    )]
    TooFar {
        t: f64,
        before: f64,
        after: f64,
        tol: f64,
    },
}

/// The interpolated ground-truth pose at `t`, or why there is none.
fn pose_at(gt: &[GroundTruth], t: f64, tol: f64) -> Result<Pose, NoGroundTruth> {
    let i = lower_bound(gt, t, |g| g.t);
    if let Some(g) = gt.get(i).filter(|g| g.t == t) {
        return Ok(g.pose);
    }
    let (Some(lo), Some(hi)) = (i.checked_sub(1).and_then(|j| gt.get(j)), gt.get(i)) else {
        return Err(NoGroundTruth::OneSided(t));
    };
    if t - lo.t > tol || hi.t - t > tol {
        return Err(NoGroundTruth::TooFar {
            t,
            before: t - lo.t,
            after: hi.t - t,
            tol,
        });
    }
    let s = (t - lo.t) / (hi.t - lo.t);
    Ok(lo.pose.interpolate(&hi.pose, s))
}

/// Reads one sequence directory: frames that could be associated, and notes on those that could
/// not. Errors if nothing at all can be associated.
pub fn read_sequence(
    dir: &Path,
    name: &str,
    split: Split,
    tolerance_s: f64,
) -> Result<(Sequence, Vec<DataError>), DataError> {
    let rgb = read_file_list(dir, "rgb.txt")?;
    let depth = if dir.join("depth.txt").is_file() {
        Some(read_file_list(dir, "depth.txt")?)
    } else {
        None
    };
    let gt = read_groundtruth(dir)?;
    let rgb_list = dir.join("rgb.txt");
    let mut frames = Vec::new();
    let mut notes = Vec::new();
    for c in &rgb {
        let depth_path = match &depth {
            None => None,
            Some(d) => match nearest_depth(d, c.t, tolerance_s) {
                Ok(d) => Some(d.path.clone()),
                Err(gap) => {
                    notes.push(DataError::line(
                        &rgb_list,
                        c.line,
                        format!(
                            "no depth frame within {tolerance_s} s of t = {:.6} s (nearest {gap:.3} s away)",
                            c.t
                        ),
                    ));
                    continue;
                }
            },
        };
        match pose_at(&gt, c.t, tolerance_s) {
            Ok(pose) => frames.push(Frame {
                color: c.path.clone(),
                depth: depth_path,
                pose: CamToWorld(pose.canonical()),
                index: frames.len(),
                timestamp: c.t,
                sequence: name.to_string(),
                split,
            }),
            Err(reason) => notes.push(DataError::line(&rgb_list, c.line, reason.to_string())),
        }
    }
    if frames.is_empty() {
        return Err(match notes.into_iter().next() {
            Some(DataError::Line { path, line, reason }) => DataError::Line {
                path,
                line,
                reason: format!("no colour frame of the sequence can be associated: {reason}"),
            },
            _ => DataError::file(&rgb_list, "sequence has no frames"),
        });
    }
    Ok((Sequence::new(name, split, frames), notes))
}

/// Reads a TUM root (one sequence directory, or a directory of them).
pub(crate) fn scan(root: &Path, tolerance_s: f64) -> Result<Scan, DataError> {
    let mut problems = Vec::new();
    let assigned = if is_sequence_dir(root) {
        vec![(root.to_path_buf(), Split::Test)]
    } else {
        let dirs = sequence_subdirs(root);
        dir_splits::assign_splits(root, &dirs, "TUM sequence directory", &mut problems)
    };
    let read: Vec<_> = assigned
        .par_iter()
        .map(|(dir, split)| read_sequence(dir, &dir_name(dir), *split, tolerance_s))
        .collect();
    let mut sequences = Vec::new();
    let mut notes = Vec::new();
    for r in read {
        match r {
            Ok((seq, mut n)) => {
                sequences.push(seq);
                notes.append(&mut n);
            }
            Err(e) => problems.push(e),
        }
    }
    let (color_intrinsics, depth_intrinsics) = match intrinsics(root, &assigned, &sequences) {
        Ok(k) => k,
        Err(e) => {
            problems.push(e);
            (None, None)
        }
    };
    Ok(Scan {
        sequences,
        depth_intrinsics,
        color_intrinsics,
        problems,
        notes,
    })
}

/// Colour and depth intrinsics of a root: its sequences' camera, scaled to the first colour and
/// depth image sizes. Sequences with different cameras are an error naming the root.
fn intrinsics(
    root: &Path,
    assigned: &[(PathBuf, Split)],
    sequences: &[Sequence],
) -> Result<(Option<Intrinsics>, Option<Intrinsics>), DataError> {
    let mut camera: Option<(Intrinsics, String)> = None;
    for (dir, _) in assigned {
        let this = sequence_camera(root, dir)?;
        match &camera {
            None => camera = Some(this),
            Some((k, source)) if *k != this.0 => {
                return Err(DataError::file(
                    root,
                    format!(
                        "sequences have different cameras ({source} and {}); put one camera.txt in the root",
                        this.1
                    ),
                ));
            }
            Some(_) => {}
        }
    }
    let Some((k, _)) = camera else {
        return Ok((None, None));
    };
    let first = sequences.iter().flat_map(|s| &s.frames).next();
    let color = match first {
        Some(f) => {
            let (w, h) = crate::image::image_size(&f.color)?;
            Some(k.scaled_to(w, h))
        }
        None => None,
    };
    Ok((color, depth_intrinsics(root, sequences, k)?))
}
