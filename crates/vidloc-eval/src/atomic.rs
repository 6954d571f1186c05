//! Atomic file writes: results are written to a temporary file in the destination directory and
//! renamed into place, so that an interrupted run never leaves a half-written file that looks
//! complete.

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::EvalError;

/// The temporary sibling of `path` (same directory, so that the rename stays on one filesystem).
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Write `path` atomically with the bytes `fill` produces. Parent directories are created.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), EvalError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(|e| EvalError::io(dir, e))?;
    }
    let tmp = temp_path(path);
    let result = (|| {
        let file = fs::File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = fs::remove_file(&tmp);
        return Err(EvalError::io(path, e));
    }
    Ok(())
}

/// Write a string atomically.
pub fn write_string_atomic(path: &Path, text: &str) -> Result<(), EvalError> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}

/// Move a finished file (e.g. a PNG a library wrote to a temporary name) into place atomically.
pub(crate) fn finish_temp(tmp: &Path, path: &Path) -> Result<(), EvalError> {
    fs::rename(tmp, path).map_err(|e| {
        let _ = fs::remove_file(tmp);
        EvalError::io(path, e)
    })
}

/// A temporary path beside `path` that keeps its extension (image encoders pick the format from it).
pub(crate) fn temp_path_keep_ext(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}
