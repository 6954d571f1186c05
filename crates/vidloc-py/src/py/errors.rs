//! Rust errors as Python exceptions. The message is the whole error chain, outermost first,
//! joined by `: ` (what the CLI prints after `error: `). An error caused by a missing file is a
//! `FileNotFoundError`, a wrong array a `ValueError`, anything else `vidloc.VidlocError`.

use std::error::Error;

use pyo3::PyErr;
use pyo3::exceptions::{PyException, PyFileNotFoundError, PyValueError};

use crate::arrays::ArrayError;

pyo3::create_exception!(
    vidloc,
    VidlocError,
    PyException,
    "An error of vidloc's Rust side; the message is its chain of causes, outermost first."
);

/// `e` and its sources, `outer: inner: innermost` (a source already quoted by its parent's
/// message is not repeated).
pub fn chain(e: &(dyn Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let part = s.to_string();
        if !text.ends_with(&part) {
            text = format!("{text}: {part}");
        }
        source = s.source();
    }
    text
}

/// Whether a missing file or directory is somewhere in `e`'s chain.
fn not_found(e: &(dyn Error + 'static)) -> bool {
    let mut current = Some(e);
    while let Some(e) = current {
        if let Some(io) = e.downcast_ref::<std::io::Error>()
            && io.kind() == std::io::ErrorKind::NotFound
        {
            return true;
        }
        current = e.source();
    }
    false
}

/// The Python exception of a Rust error.
pub fn to_py(e: &(dyn Error + 'static)) -> PyErr {
    let message = chain(e);
    if e.downcast_ref::<ArrayError>().is_some() {
        PyValueError::new_err(message)
    } else if not_found(e) {
        PyFileNotFoundError::new_err(message)
    } else {
        VidlocError::new_err(message)
    }
}

/// `?` for Rust results in the bindings.
pub trait IntoPy<T> {
    fn py_err(self) -> Result<T, PyErr>;
}

impl<T, E: Error + 'static> IntoPy<T> for Result<T, E> {
    fn py_err(self) -> Result<T, PyErr> {
        self.map_err(|e| to_py(&e))
    }
}

/// `FileNotFoundError` naming `path` when it does not exist (before the Rust side, whose errors
/// for a missing root are about layouts or models rather than the file).
pub fn must_exist(path: &std::path::Path, what: &str) -> Result<(), PyErr> {
    if path.exists() {
        Ok(())
    } else {
        Err(PyFileNotFoundError::new_err(format!(
            "{what} {}: no such file or directory",
            path.display()
        )))
    }
}
