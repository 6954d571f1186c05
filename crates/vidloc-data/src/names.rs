//! The names datasets and sequences get from their directories (shared by the dataset scan and
//! the format readers, which look cameras up by name).

use std::path::Path;

/// The last component of `dir` (the whole path where it has none, e.g. `/`).
pub(crate) fn dir_name(dir: &Path) -> String {
    dir.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| dir.display().to_string())
}

/// A dataset's name: the name of its root directory, resolved (so `.` names the directory).
pub(crate) fn scene_name(root: &Path) -> String {
    let canonical = root.canonicalize().unwrap_or_else(|_| root.to_path_buf());
    match canonical.file_name() {
        Some(n) => n.to_string_lossy().into_owned(),
        None => root.display().to_string(),
    }
}
