//! Atomic writes of evaluation outputs: [`vidloc_data::atomic`] (the workspace's one atomic
//! writer), its errors naming the file as [`EvalError`]s.

use std::io::Write;
use std::path::Path;

use crate::EvalError;

/// Write `path` atomically with the bytes `fill` produces. Parent directories are created.
pub fn write_atomic<F>(path: &Path, fill: F) -> Result<(), EvalError>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    vidloc_data::atomic::write_with(path, fill).map_err(|e| EvalError::io(path, e))
}

/// Write a string atomically.
pub fn write_string_atomic(path: &Path, text: &str) -> Result<(), EvalError> {
    write_atomic(path, |w| w.write_all(text.as_bytes()))
}
