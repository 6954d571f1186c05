//! Frame sources backed by image files: dataset sequences, folders and list files.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use vidloc_geometry::CamToWorld;

use super::{FrameSource, SourceFrame, SourceKind, SourceOptions, timestamps_for};
use vidloc_data::image::{load_depth_scaled, load_rgb};
use vidloc_data::text::{content_lines, parse_finite, read_to_string};
use vidloc_data::{DataError, Dataset, Sequence, detect_layout};

/// One frame's files before decoding.
#[derive(Debug, Clone, PartialEq)]
pub struct FileFrame {
    pub color: Option<PathBuf>,
    pub depth: Option<PathBuf>,
    pub timestamp: f64,
    pub truth: Option<CamToWorld>,
}

/// Whether `path` names a PNG or JPEG file (by extension).
pub fn is_image_file(path: &Path) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    matches!(ext.as_deref(), Some("png" | "jpg" | "jpeg"))
}

/// Whether the file `path` is one PNG or JPEG image — by its extension, or by its first bytes
/// (a frame saved without an extension) — rather than a list file.
pub(crate) fn is_single_image(path: &Path) -> bool {
    if is_image_file(path) {
        return true;
    }
    let mut head = [0u8; 8];
    let read = std::fs::File::open(path).and_then(|mut f| std::io::Read::read(&mut f, &mut head));
    match read {
        Ok(n) => {
            head[..n].starts_with(&[0x89, b'P', b'N', b'G']) || head[..n].starts_with(&[0xFF, 0xD8, 0xFF])
        }
        Err(_) => false,
    }
}

/// One image file as the only frame (colour; its time from the options, 0 by default).
pub(crate) fn single_image_frames(path: &Path, options: &SourceOptions) -> Result<Vec<FileFrame>, DataError> {
    let timestamp = timestamps_for(1, options)?[0];
    Ok(vec![FileFrame {
        color: Some(path.to_path_buf()),
        depth: None,
        timestamp,
        truth: None,
    }])
}

const DEPTH_SUFFIXES: [&str; 3] = [".depth", "_depth", "-depth"];
const COLOR_SUFFIXES: [&str; 6] = [".color", "_color", "-color", ".rgb", "_rgb", "-rgb"];

/// The pairing key of a file stem and whether it is a depth image (see the naming rule in the
/// module documentation of [`crate::frames`]).
fn pairing_key(stem: &str) -> (String, bool) {
    for s in DEPTH_SUFFIXES {
        if let Some(k) = stem.strip_suffix(s) {
            return (k.to_string(), true);
        }
    }
    for s in COLOR_SUFFIXES {
        if let Some(k) = stem.strip_suffix(s) {
            return (k.to_string(), false);
        }
    }
    (stem.to_string(), false)
}

/// Pairs the image files of a folder into frames by the naming rule, sorted by colour file name
/// (frames without timestamps: `timestamp` is 0).
pub fn pair_folder(dir: &Path) -> Result<Vec<FileFrame>, DataError> {
    let mut by_key: BTreeMap<String, (Option<PathBuf>, Option<PathBuf>)> = BTreeMap::new();
    let entries = std::fs::read_dir(dir).map_err(|e| DataError::io(dir, e))?;
    let mut paths = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| DataError::io(dir, e))?.path();
        if path.is_file() && is_image_file(&path) {
            paths.push(path);
        }
    }
    paths.sort();
    for path in paths {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let (key, is_depth) = pairing_key(&stem);
        let slot = by_key.entry(key).or_default();
        let target = if is_depth { &mut slot.1 } else { &mut slot.0 };
        if let Some(previous) = target {
            return Err(DataError::file(
                &path,
                format!(
                    "pairs with the same frame as {} (two {} images of one frame)",
                    previous.display(),
                    if is_depth { "depth" } else { "colour" }
                ),
            ));
        }
        *target = Some(path);
    }
    let mut frames: Vec<(PathBuf, Option<PathBuf>)> = Vec::with_capacity(by_key.len());
    for (_, (color, depth)) in by_key {
        match color {
            Some(c) => frames.push((c, depth)),
            None => {
                let d = depth.expect("a slot has a colour or a depth image");
                return Err(DataError::file(
                    &d,
                    "depth image without a colour image of the same frame",
                ));
            }
        }
    }
    frames.sort_by(|a, b| a.0.cmp(&b.0));
    if frames.iter().any(|f| f.1.is_some())
        && let Some((c, _)) = frames.iter().find(|f| f.1.is_none())
    {
        return Err(DataError::file(
            c,
            "no depth image for this frame (other frames of the folder have one)",
        ));
    }
    Ok(frames
        .into_iter()
        .map(|(color, depth)| FileFrame {
            color: Some(color),
            depth,
            timestamp: 0.0,
            truth: None,
        })
        .collect())
}

/// The frames of a folder with their timestamps.
pub(crate) fn folder_frames(dir: &Path, options: &SourceOptions) -> Result<Vec<FileFrame>, DataError> {
    let mut frames = pair_folder(dir)?;
    if frames.is_empty() {
        return Err(DataError::file(dir, "no PNG or JPEG images in this folder"));
    }
    let stamps = timestamps_for(frames.len(), options)?;
    for (f, t) in frames.iter_mut().zip(stamps) {
        f.timestamp = t;
    }
    Ok(frames)
}

/// The frames of a list file: `path`, `timestamp path` or `timestamp path depth_path` per line.
pub(crate) fn list_frames(list: &Path, options: &SourceOptions) -> Result<Vec<FileFrame>, DataError> {
    let text = read_to_string(list)?;
    let base = list.parent().unwrap_or(Path::new("."));
    let mut frames = Vec::new();
    let mut stamped = None;
    for (line, content) in content_lines(&text, true) {
        let fields: Vec<&str> = content.split_whitespace().collect();
        let (t, color, depth) = match fields.as_slice() {
            [p] => (None, p, None),
            [t, p] => (Some(parse_finite(list, line, t, "timestamp")?), p, None),
            [t, p, d] => (Some(parse_finite(list, line, t, "timestamp")?), p, Some(d)),
            _ => {
                return Err(DataError::line(
                    list,
                    line,
                    format!(
                        "expected 'path', 'timestamp path' or 'timestamp path depth_path', found {} fields",
                        fields.len()
                    ),
                ));
            }
        };
        if *stamped.get_or_insert(t.is_some()) != t.is_some() {
            return Err(DataError::line(
                list,
                line,
                "every line needs a timestamp when one line has one",
            ));
        }
        let color = base.join(color);
        if !color.is_file() {
            return Err(DataError::line(
                list,
                line,
                format!("image {} does not exist", color.display()),
            ));
        }
        let depth = depth.map(|d| base.join(d));
        if let Some(d) = depth.as_ref().filter(|d| !d.is_file()) {
            return Err(DataError::line(
                list,
                line,
                format!("depth image {} does not exist", d.display()),
            ));
        }
        frames.push(FileFrame {
            color: Some(color),
            depth,
            timestamp: t.unwrap_or(0.0),
            truth: None,
        });
    }
    if frames.is_empty() {
        return Err(DataError::file(list, "the list names no frames"));
    }
    if stamped != Some(true) {
        let stamps = timestamps_for(frames.len(), options)?;
        for (f, t) in frames.iter_mut().zip(stamps) {
            f.timestamp = t;
        }
    }
    Ok(frames)
}

/// The dataset sequence `dir` is (or the only sequence of the dataset root `dir`), with the
/// dataset's depth units; `None` when `dir` is no dataset sequence.
pub(crate) fn dataset_sequence(dir: &Path) -> Result<Option<(Sequence, f64)>, DataError> {
    if detect_layout(dir).is_ok() {
        let dataset = Dataset::open(dir)?;
        let units = dataset.depth_units_per_metre();
        let mut seqs = dataset.sequences;
        if seqs.len() != 1 {
            let names: Vec<&str> = seqs.iter().map(|s| s.name.as_str()).collect();
            return Err(DataError::file(
                dir,
                format!(
                    "a dataset of {} sequences; give one sequence directory ({})",
                    names.len(),
                    names.join(", ")
                ),
            ));
        }
        return Ok(Some((seqs.remove(0), units)));
    }
    let (Some(parent), Some(name)) = (dir.parent(), dir.file_name()) else {
        return Ok(None);
    };
    let parent = if parent.as_os_str().is_empty() {
        Path::new(".")
    } else {
        parent
    };
    if detect_layout(parent).is_err() {
        return Ok(None);
    }
    let dataset = Dataset::open(parent)?;
    let units = dataset.depth_units_per_metre();
    let name = name.to_string_lossy();
    Ok(dataset
        .sequences
        .into_iter()
        .find(|s| s.name == name)
        .map(|s| (s, units)))
}

/// The source of a dataset sequence (ground truth kept, dataset timestamps and depth units).
pub(crate) fn sequence_source(
    seq: Sequence,
    units: f64,
    options: &SourceOptions,
) -> Result<FrameSource, DataError> {
    let frames = seq
        .frames
        .iter()
        .map(|f| FileFrame {
            color: Some(f.color.clone()),
            depth: f.depth.clone(),
            timestamp: f.timestamp,
            truth: Some(f.pose),
        })
        .collect();
    let description = format!("sequence {} ({} frames)", seq.name, seq.frames.len());
    let options = SourceOptions {
        depth_units_per_metre: units,
        ..options.clone()
    };
    let mut source = file_source(SourceKind::Sequence, description, frames, &options, seq.lens);
    source.sequence = Some(seq);
    Ok(source)
}

/// A source decoding `frames` one at a time.
pub(crate) fn file_source(
    kind: SourceKind,
    description: String,
    frames: Vec<FileFrame>,
    options: &SourceOptions,
    lens: Option<vidloc_data::lens::CameraLens>,
) -> FrameSource {
    let len = frames.len();
    let (units, color, depth) = (
        options.depth_units_per_metre,
        options.load_color,
        options.load_depth,
    );
    // A dataset sequence's frames are undistorted with its lens, as training saw them.
    let iter = frames.into_iter().enumerate().map(move |(index, f)| {
        let rgb = match f.color.as_ref().filter(|_| color) {
            Some(p) => Some(load_rgb(p).map_err(DataError::from)?),
            None => None,
        };
        let depth = match f.depth.as_ref().filter(|_| depth) {
            Some(p) => Some(load_depth_scaled(p, units).map_err(DataError::from)?),
            None => None,
        };
        let (rgb, depth) = match lens {
            Some(lens) => (
                rgb.map(|img| lens.undistort_rgb(&img)),
                depth.map(|img| lens.undistort_depth(&img)),
            ),
            None => (rgb, depth),
        };
        let name = f
            .color
            .as_ref()
            .or(f.depth.as_ref())
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        Ok(SourceFrame {
            index,
            timestamp: f.timestamp,
            name,
            rgb,
            depth,
            truth: f.truth,
        })
    });
    FrameSource {
        kind,
        description,
        sequence: None,
        frames: Box::new(iter),
        len: Some(len),
    }
}
