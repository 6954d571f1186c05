//! Cambridge Landmarks (PoseNet) layout:
//!
//! ```text
//! <scene>/dataset_train.txt, dataset_test.txt
//!     3 header lines, then   seqN/frameNNNNN.png  X Y Z  W P Q R
//! <scene>/seqN/frameNNNNN.png
//! ```
//!
//! `X Y Z` is the camera centre in the world. `W P Q R` is the quaternion of the VisualSFM
//! camera rotation, which maps world to camera coordinates; the camera-to-world orientation is its
//! inverse. (Rotation errors are the same either way; positions and scene-coordinate geometry are
//! not.) Sequences are the `seqN` directories, frames ordered by their number. Cambridge has no
//! depth and no clock: timestamps are `index / 30.0`.

use std::collections::BTreeMap;
use std::path::Path;

use vidloc_geometry::{CamToWorld, Pose, Quat};

use crate::scan::Scan;
use crate::text::{parse_all_finite, read_to_string};
use crate::{DataError, Frame, Sequence, Split};

/// Name of the training list.
pub const TRAIN_LIST: &str = "dataset_train.txt";
/// Name of the test list.
pub const TEST_LIST: &str = "dataset_test.txt";
/// Header lines before the first frame.
const HEADER_LINES: usize = 3;

/// One parsed line of a list: `(sequence, frame number, image path relative to the root, pose)`.
type Entry = (String, usize, String, CamToWorld);

/// Parses one frame line (1-based `line` for errors).
fn parse_line(path: &Path, line: usize, content: &str) -> Result<Entry, DataError> {
    let fields: Vec<&str> = content.split_whitespace().collect();
    if fields.len() != 8 {
        return Err(DataError::line(
            path,
            line,
            format!("expected 8 fields (image X Y Z W P Q R), found {}", fields.len()),
        ));
    }
    let image = fields[0].replace('\\', "/");
    let (sequence, file) = image.split_once('/').ok_or_else(|| {
        DataError::line(
            path,
            line,
            format!("image '{image}' is not inside a seqN directory"),
        )
    })?;
    let digits: String = file.chars().filter(|c| c.is_ascii_digit()).collect();
    let index: usize = digits
        .parse()
        .map_err(|_| DataError::line(path, line, format!("image '{image}' has no frame number")))?;
    let v = parse_all_finite(path, line, &fields[1..], "pose value")?;
    let world_to_cam_rot = Quat::from_wxyz(v[3], v[4], v[5], v[6])
        .map_err(|e| DataError::line(path, line, format!("bad quaternion: {e}")))?;
    let pose = CamToWorld(Pose::new(
        world_to_cam_rot.inverse().canonical(),
        [v[0], v[1], v[2]],
    ));
    Ok((sequence.to_string(), index, image.clone(), pose))
}

/// Reads a Cambridge scene. Missing list files are fatal; bad lines and missing images are
/// collected as problems.
pub(crate) fn scan(root: &Path) -> Result<Scan, DataError> {
    let mut problems = Vec::new();
    let mut sequences = Vec::new();
    for (file, split) in [(TRAIN_LIST, Split::Train), (TEST_LIST, Split::Test)] {
        let path = root.join(file);
        if !path.is_file() {
            return Err(DataError::file(
                &path,
                format!("missing frame list (a Cambridge scene needs {TRAIN_LIST} and {TEST_LIST})"),
            ));
        }
        let text = read_to_string(&path)?;
        let mut by_seq: BTreeMap<String, Vec<Frame>> = BTreeMap::new();
        for (i, content) in text.lines().enumerate().skip(HEADER_LINES) {
            let (line, content) = (i + 1, content.trim());
            if content.is_empty() {
                continue;
            }
            match parse_line(&path, line, content) {
                Err(e) => problems.push(e),
                Ok((sequence, index, image, pose)) => {
                    let color = root.join(&image);
                    if !color.is_file() {
                        problems.push(DataError::line(
                            &path,
                            line,
                            format!("image {} does not exist", color.display()),
                        ));
                        continue;
                    }
                    by_seq.entry(sequence.clone()).or_default().push(Frame {
                        color,
                        depth: None,
                        pose,
                        index,
                        timestamp: index as f64 / 30.0,
                        sequence,
                        split,
                    });
                }
            }
        }
        for (name, mut frames) in by_seq {
            frames.sort_by_key(|f| f.index);
            sequences.push(Sequence::new(name, split, frames));
        }
    }
    Ok(Scan::color_only(sequences, None, problems))
}
