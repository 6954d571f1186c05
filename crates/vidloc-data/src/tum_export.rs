//! Export of any RGB-D dataset (7-Scenes, vidloc's synthetic scenes, TUM itself) as TUM RGB-D
//! folders, so that tools that read only TUM (the relocforests reference implementation, TUM's
//! own evaluation scripts) see exactly the frames vidloc trains and tests on.
//!
//! ```text
//! OUT/scene.json                  {"intrinsics": …}: the depth camera (vidloc reads it back)
//! OUT/TrainSplit.txt, TestSplit.txt   "train" / "test"
//! OUT/train/, OUT/test/           one TUM sequence per split:
//!     rgb.txt, depth.txt          "timestamp rgb/000000.png"
//!     groundtruth.txt             "timestamp tx ty tz qx qy qz qw" (camera-to-world)
//!     rgb/, depth/                colour files copied as they are; depth as 16-bit PNG,
//!                                 5000 units per metre, 0 = no reading
//! ```
//!
//! The sequences of a split follow each other in one folder: frame `k` of the split has the
//! timestamp `k / 30` s plus one second per earlier sequence, so colour, depth and pose of a
//! frame share a timestamp exactly and no frame is associated across a sequence boundary.
//! Everything is written into `OUT.partial` first and renamed to `OUT` at the end, so an
//! interrupted export never looks complete.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::atomic::{Commit, publish_dir, write_bytes_atomic, write_committed_data};
use crate::image::load_depth_scaled;
use crate::sevenscenes::{SCENE_JSON, TEST_SPLIT, TRAIN_SPLIT, write_depth_png};
use crate::{DataError, Dataset, Frame, Split};

/// Depth units per metre of the exported depth images (TUM's convention).
pub const TUM_DEPTH_UNITS_PER_METRE: f64 = 5000.0;
/// Seconds between consecutive frames of a sequence in the exported timestamps.
const FRAME_PERIOD_S: f64 = 1.0 / 30.0;
/// Extra seconds between the last frame of a sequence and the first of the next.
const SEQUENCE_GAP_S: f64 = 1.0;

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TumExport {
    /// Folder of each split that has frames, with its frame count.
    pub splits: Vec<(Split, PathBuf, usize)>,
    /// Valid depth readings too far for 16 bits at 5000 units per metre (≥ 13.107 m), written
    /// as 0 (no reading).
    pub depth_out_of_range: usize,
}

/// Export `dataset` as TUM folders under `out` (see the module docs). `out` must not exist yet.
impl TumExport {
    /// What `vidloc dataset export` prints: one line per split folder, and a note on depth
    /// readings that did not fit.
    pub fn render(&self) -> String {
        let mut out = String::new();
        for (split, dir, frames) in &self.splits {
            out.push_str(&format!("{split}: {frames} frames -> {}\n", dir.display()));
        }
        if self.depth_out_of_range > 0 {
            out.push_str(&format!(
                "note: {} depth readings beyond 13.107 m written as 0 (no reading)\n",
                self.depth_out_of_range
            ));
        }
        out
    }
}

pub fn export_tum(dataset: &Dataset, out: &Path) -> Result<TumExport, DataError> {
    if out.exists() {
        return Err(DataError::file(out, "already exists; refusing to overwrite it"));
    }
    let intrinsics = dataset
        .depth_intrinsics
        .ok_or_else(|| DataError::file(&dataset.root, "dataset has no depth intrinsics (no depth images)"))?;
    let partial = partial_path(out);
    if partial.exists() {
        std::fs::remove_dir_all(&partial).map_err(|e| DataError::io(&partial, e))?;
    }
    let mut splits = Vec::new();
    let mut depth_out_of_range = 0;
    for split in Split::ALL {
        let frames: Vec<&Frame> = dataset.frames(split).collect();
        if frames.is_empty() {
            continue;
        }
        let name = split.to_string();
        let dir = partial.join(&name);
        depth_out_of_range += export_split(dataset, &frames, &dir)?;
        let list = if split == Split::Train {
            TRAIN_SPLIT
        } else {
            TEST_SPLIT
        };
        write_bytes_atomic(&partial.join(list), format!("{name}\n").as_bytes())?;
        splits.push((split, out.join(&name), frames.len()));
    }
    if splits.is_empty() {
        return Err(DataError::file(&dataset.root, "dataset has no frames to export"));
    }
    let scene = serde_json::json!({ "intrinsics": intrinsics });
    let text = serde_json::to_string_pretty(&scene).expect("intrinsics serialize") + "\n";
    write_bytes_atomic(&partial.join(SCENE_JSON), text.as_bytes())?;
    // The frames were written plainly into the partial directory (see `export_frame`).
    publish_dir(&partial, out, None).map_err(|e| DataError::io(out, e))?;
    Ok(TumExport {
        splits,
        depth_out_of_range,
    })
}

fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    out.with_file_name(name)
}

/// One split's frames into one TUM folder; returns the out-of-range depth count.
fn export_split(dataset: &Dataset, frames: &[&Frame], dir: &Path) -> Result<usize, DataError> {
    for sub in ["rgb", "depth"] {
        let d = dir.join(sub);
        std::fs::create_dir_all(&d).map_err(|e| DataError::io(&d, e))?;
    }
    // Timestamps: frame period within a sequence, plus a gap at each sequence change.
    let mut stamps = Vec::with_capacity(frames.len());
    let mut t = 0.0;
    for (k, f) in frames.iter().enumerate() {
        if k > 0 {
            t += FRAME_PERIOD_S;
            if f.sequence != frames[k - 1].sequence {
                t += SEQUENCE_GAP_S;
            }
        }
        stamps.push(t);
    }
    let units = dataset.depth_units_per_metre();
    let names: Vec<ExportedFrame> = frames
        .par_iter()
        .enumerate()
        .map(|(k, f)| export_frame(f, k, dir, units))
        .collect::<Result<_, _>>()?;
    let mut rgb = String::from("# colour images\n# timestamp filename\n");
    let mut depth =
        String::from("# depth images (5000 units per metre, 0 = no reading)\n# timestamp filename\n");
    let mut gt =
        String::from("# ground truth trajectory (camera-to-world)\n# timestamp tx ty tz qx qy qz qw\n");
    for ((f, t), n) in frames.iter().zip(&stamps).zip(&names) {
        let _ = writeln!(rgb, "{t:.6} {}", n.rgb);
        let _ = writeln!(depth, "{t:.6} {}", n.depth);
        let p = f.pose.position();
        let [w, x, y, z] = f.pose.orientation().to_wxyz();
        let _ = writeln!(
            gt,
            "{t:.6} {:.9} {:.9} {:.9} {x:.9} {y:.9} {z:.9} {w:.9}",
            p[0], p[1], p[2]
        );
    }
    write_bytes_atomic(&dir.join("rgb.txt"), rgb.as_bytes())?;
    write_bytes_atomic(&dir.join("depth.txt"), depth.as_bytes())?;
    write_bytes_atomic(&dir.join("groundtruth.txt"), gt.as_bytes())?;
    Ok(names.iter().map(|n| n.depth_out_of_range).sum())
}

/// The files written for one frame.
struct ExportedFrame {
    rgb: String,
    depth: String,
    depth_out_of_range: usize,
}

/// Copy the colour file and convert the depth image of frame `k` (names relative to `dir`),
/// written plainly: `dir` is inside the partial directory, synced once and renamed into place
/// when complete ([`crate::atomic::Commit::Staged`]).
fn export_frame(f: &Frame, k: usize, dir: &Path, units: f64) -> Result<ExportedFrame, DataError> {
    let ext = f
        .color
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_else(|| "png".into());
    let rgb_name = format!("rgb/{k:06}.{ext}");
    let bytes = std::fs::read(&f.color).map_err(|e| DataError::io(&f.color, e))?;
    write_committed_data(&dir.join(&rgb_name), Commit::Staged, |w| w.write_all(&bytes))?;
    let depth_path = f
        .depth
        .as_ref()
        .ok_or_else(|| DataError::file(&f.color, "frame has no depth image"))?;
    let d = load_depth_scaled(depth_path, units)?;
    let depth_name = format!("depth/{k:06}.png");
    let depth_out_of_range = write_depth_png(
        &dir.join(&depth_name),
        d.width,
        d.height,
        &d.data,
        TUM_DEPTH_UNITS_PER_METRE,
        0,
        Commit::Staged,
    )?;
    Ok(ExportedFrame {
        rgb: rgb_name,
        depth: depth_name,
        depth_out_of_range,
    })
}
