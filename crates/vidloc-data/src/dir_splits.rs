//! Splits of a root whose sequences are subdirectories (TUM RGB-D, Oxford RobotCar):
//! `TrainSplit.txt` / `TestSplit.txt` list subdirectory names one per line; without either file
//! every sequence is in the test split.

use std::path::{Path, PathBuf};

use crate::sevenscenes::{TEST_SPLIT, TRAIN_SPLIT};
use crate::text::{content_lines, read_to_string};
use crate::{DataError, Split};

/// The subdirectories of `root` for which `is_sequence` holds, sorted by name.
pub(crate) fn sequence_subdirs(root: &Path, is_sequence: impl Fn(&Path) -> bool) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir() && is_sequence(p))
        .collect();
    dirs.sort();
    dirs
}

/// Which of `dirs` are in which split, training first, each group in name order. `kind` names a
/// sequence directory in errors (e.g. "TUM sequence directory"); bad split lines are collected
/// in `problems`.
pub(crate) fn assign_splits(
    root: &Path,
    dirs: &[PathBuf],
    kind: &str,
    problems: &mut Vec<DataError>,
) -> Vec<(PathBuf, Split)> {
    let train = root.join(TRAIN_SPLIT);
    let test = root.join(TEST_SPLIT);
    if !train.is_file() && !test.is_file() {
        return dirs.iter().map(|d| (d.clone(), Split::Test)).collect();
    }
    let mut out: Vec<(PathBuf, Split)> = Vec::new();
    for (path, split) in [(train, Split::Train), (test, Split::Test)] {
        if !path.is_file() {
            continue;
        }
        let text = match read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                problems.push(e);
                continue;
            }
        };
        for (line, entry) in content_lines(&text, true) {
            let dir = root.join(entry);
            if !dirs.contains(&dir) {
                problems.push(DataError::line(
                    &path,
                    line,
                    format!("split names '{entry}' but {} is not a {kind}", dir.display()),
                ));
            } else if out.iter().any(|(d, _)| *d == dir) {
                problems.push(DataError::line(&path, line, format!("'{entry}' is listed twice")));
            } else {
                out.push((dir, split));
            }
        }
    }
    out.sort_by(|a, b| (a.1, &a.0).cmp(&(b.1, &b.0)));
    out
}
