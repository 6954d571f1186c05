//! Reading a 7-Scenes scene directory into sequences.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use super::names::{FrameFile, parse_frame_file, parse_split_entry, sequence_dir_name};
use super::pose_txt::read_pose_txt;
use crate::scan::{Scan, depth_intrinsics};
use crate::text::{content_lines, read_to_string};
use crate::{DataError, Frame, Intrinsics, Sequence, Split};

/// Name of the training split file.
pub const TRAIN_SPLIT: &str = "TrainSplit.txt";
/// Name of the test split file.
pub const TEST_SPLIT: &str = "TestSplit.txt";
/// Optional scene description written by the synthetic generator.
pub const SCENE_JSON: &str = "scene.json";

/// 7-Scenes records at 30 Hz without timestamps; a synthetic scene's `scene.json` may name
/// another rate (`"frame_rate_hz"`).
const FRAME_RATE_HZ: f64 = 30.0;

/// The sequence numbers of a split file, with the line each is on. Bad lines are errors.
pub fn read_split_file(path: &Path) -> Result<Vec<(usize, u32)>, DataError> {
    let text = read_to_string(path)?;
    content_lines(&text, false)
        .map(|(line, entry)| {
            parse_split_entry(entry).map(|n| (line, n)).ok_or_else(|| {
                DataError::line(
                    path,
                    line,
                    format!("'{entry}' is not a sequence name like 'sequence1'"),
                )
            })
        })
        .collect()
}

/// The `"intrinsics"` object of a `scene.json` (other keys are ignored).
pub fn read_intrinsics_json(path: &Path) -> Result<Intrinsics, DataError> {
    #[derive(serde::Deserialize)]
    struct SceneJson {
        intrinsics: Intrinsics,
    }
    let k = parse_scene_json::<SceneJson>(path)?.intrinsics;
    let finite = [k.fx, k.fy, k.cx, k.cy].iter().all(|v| v.is_finite());
    if !finite || k.fx <= 0.0 || k.fy <= 0.0 || k.width == 0 || k.height == 0 {
        return Err(DataError::file(
            path,
            "intrinsics must have positive finite focal lengths and size",
        ));
    }
    Ok(k)
}

/// The keys of a `scene.json` that `T` names (others are ignored); a malformed file is an error
/// naming its line.
fn parse_scene_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, DataError> {
    let text = read_to_string(path)?;
    serde_json::from_str(&text)
        .map_err(|e| DataError::line(path, e.line().max(1), format!("bad scene description: {e}")))
}

/// The frame rate of a scene: `"frame_rate_hz"` of its `scene.json` when it has one, else 30 Hz.
fn frame_rate_hz(root: &Path) -> Result<f64, DataError> {
    #[derive(serde::Deserialize)]
    struct SceneJson {
        frame_rate_hz: Option<f64>,
    }
    let path = root.join(SCENE_JSON);
    if !path.is_file() {
        return Ok(FRAME_RATE_HZ);
    }
    match parse_scene_json::<SceneJson>(&path)?.frame_rate_hz {
        None => Ok(FRAME_RATE_HZ),
        Some(hz) if hz.is_finite() && hz > 0.0 => Ok(hz),
        Some(hz) => Err(DataError::file(
            &path,
            format!("frame_rate_hz must be positive, got {hz}"),
        )),
    }
}

/// Reads a scene directory. Missing split files are fatal; per-sequence and per-frame problems
/// are collected and the offending frames or sequences left out.
pub(crate) fn scan(root: &Path) -> Result<Scan, DataError> {
    let mut problems = Vec::new();
    let mut wanted: Vec<(u32, Split)> = Vec::new();
    for (file, split) in [(TRAIN_SPLIT, Split::Train), (TEST_SPLIT, Split::Test)] {
        let path = root.join(file);
        if !path.is_file() {
            return Err(DataError::file(
                &path,
                format!("missing split file (a 7-Scenes scene needs {TRAIN_SPLIT} and {TEST_SPLIT})"),
            ));
        }
        match read_split_file(&path) {
            Err(e) => problems.push(e),
            Ok(entries) => {
                for (line, n) in entries {
                    let dir = root.join(sequence_dir_name(n));
                    if let Some((_, other)) = wanted.iter().find(|(m, _)| *m == n) {
                        problems.push(DataError::line(
                            &path,
                            line,
                            format!("sequence{n} is already listed in the {other} split"),
                        ));
                    } else if !dir.is_dir() {
                        problems.push(DataError::line(
                            &path,
                            line,
                            format!("split names sequence{n} but {} does not exist", dir.display()),
                        ));
                    } else {
                        wanted.push((n, split));
                    }
                }
            }
        }
    }
    wanted.sort_by_key(|&(n, split)| (split, n));
    let hz = frame_rate_hz(root)?;

    let read: Vec<(Option<Sequence>, Vec<DataError>)> = wanted
        .par_iter()
        .map(|&(n, split)| read_sequence(root, n, split, hz))
        .collect();
    let mut sequences = Vec::new();
    for (seq, mut errs) in read {
        problems.append(&mut errs);
        sequences.extend(seq);
    }

    let depth_intrinsics = match depth_intrinsics(root, &sequences, Intrinsics::SEVEN_SCENES_DEPTH) {
        Ok(k) => k,
        Err(e) => {
            problems.push(e);
            None
        }
    };
    Ok(Scan {
        sequences,
        depth_intrinsics,
        color_intrinsics: None,
        problems,
        notes: Vec::new(),
    })
}

#[derive(Default)]
struct FrameFiles {
    color: Option<PathBuf>,
    depth: Option<PathBuf>,
    pose: Option<PathBuf>,
}

/// Reads `seq-NN` recorded at `hz` frames per second. Returns the sequence (unless it has no
/// usable frame) and its problems.
fn read_sequence(root: &Path, n: u32, split: Split, hz: f64) -> (Option<Sequence>, Vec<DataError>) {
    let name = sequence_dir_name(n);
    let dir = root.join(&name);
    let mut problems = Vec::new();
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) => return (None, vec![DataError::io(&dir, e)]),
    };
    let mut by_index: BTreeMap<usize, FrameFiles> = BTreeMap::new();
    for entry in entries {
        let entry = match entry {
            Ok(e) => e,
            Err(e) => return (None, vec![DataError::io(&dir, e)]),
        };
        let file_name = entry.file_name();
        let Some((index, kind)) = file_name.to_str().and_then(parse_frame_file) else {
            continue;
        };
        let files = by_index.entry(index).or_default();
        let path = entry.path();
        match kind {
            // A PNG wins over a JPEG of the same frame.
            FrameFile::ColorPng => files.color = Some(path),
            FrameFile::ColorJpg => {
                files.color.get_or_insert(path);
            }
            FrameFile::Depth => files.depth = Some(path),
            FrameFile::Pose => files.pose = Some(path),
        }
    }
    let with_depth = by_index.values().any(|f| f.depth.is_some());

    let results: Vec<Result<Frame, DataError>> = by_index
        .into_par_iter()
        .map(|(index, files)| {
            let stem = dir.join(format!("frame-{index:06}"));
            let pose_path = files.pose.ok_or_else(|| {
                DataError::file(
                    &stem.with_extension("pose.txt"),
                    "missing pose file for this frame",
                )
            })?;
            let color = files.color.ok_or_else(|| {
                DataError::file(
                    &stem.with_extension("color.png"),
                    "missing colour image (.color.png or .color.jpg)",
                )
            })?;
            if with_depth && files.depth.is_none() {
                return Err(DataError::file(
                    &stem.with_extension("depth.png"),
                    "missing depth image (other frames of the sequence have one)",
                ));
            }
            let pose = read_pose_txt(&pose_path)?;
            Ok(Frame {
                color,
                depth: files.depth,
                pose,
                index,
                timestamp: index as f64 / hz,
                sequence: name.clone(),
                split,
            })
        })
        .collect();
    let mut frames = Vec::with_capacity(results.len());
    for r in results {
        match r {
            Ok(f) => frames.push(f),
            Err(e) => problems.push(e),
        }
    }
    if frames.is_empty() {
        if problems.is_empty() {
            problems.push(DataError::file(&dir, "sequence has no frames"));
        }
        return (None, problems);
    }
    (Some(Sequence::new(name, split, frames)), problems)
}
