//! The one error type of the crate. Every variant names the file it is about (and the line,
//! where the problem is on a line), so that a user can open the file and fix it.

use std::path::{Path, PathBuf};

/// Why a dataset, an image or a cache could not be read or written.
///
/// Display is one line, `<path>:<line>: <reason>` or `<path>: <reason>`.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// The operating system refused to read or write the file.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    /// A text file has a bad line.
    #[error("{}:{line}: {reason}", path.display())]
    Line {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    /// A file (or directory) is missing, malformed or inconsistent as a whole.
    #[error("{}: {reason}", path.display())]
    File { path: PathBuf, reason: String },
    /// An image cannot be read or decoded, or has the wrong pixel format.
    #[error(transparent)]
    Image(#[from] vidloc_image::ImageError),
    /// A clip specification does not fit the sequence it is applied to.
    #[error("{what}: {reason}")]
    Clip { what: String, reason: String },
    /// No known dataset layout was recognised in a directory.
    #[error("{}: {reason}", path.display())]
    Layout { path: PathBuf, reason: String },
}

/// Constructors, public so that the crates above build the same one-line errors for the files
/// they read (a run's metrics, a feature cache) instead of strings.
impl DataError {
    pub fn io(path: &Path, error: std::io::Error) -> DataError {
        DataError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
    pub fn line(path: &Path, line: usize, reason: impl Into<String>) -> DataError {
        DataError::Line {
            path: path.to_path_buf(),
            line,
            reason: reason.into(),
        }
    }
    pub fn file(path: &Path, reason: impl Into<String>) -> DataError {
        DataError::File {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
    pub(crate) fn image(path: &Path, reason: impl Into<String>) -> DataError {
        DataError::Image(vidloc_image::ImageError::image(path, reason))
    }

    /// The file the error is about, if it is about one.
    pub fn path(&self) -> Option<&Path> {
        match self {
            DataError::Io { path, .. }
            | DataError::Line { path, .. }
            | DataError::File { path, .. }
            | DataError::Layout { path, .. } => Some(path),
            DataError::Image(e) => Some(e.path()),
            DataError::Clip { .. } => None,
        }
    }

    /// The 1-based line the error is about, if it is about one.
    pub fn line_number(&self) -> Option<usize> {
        match self {
            DataError::Line { line, .. } => Some(*line),
            _ => None,
        }
    }
}

/// A name that is not one of the values a setting takes (a split, an input mode, a camera, a
/// scene): what was given and what would have been accepted.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown {what} '{given}' (expected {expected})")]
pub struct UnknownName {
    /// What the name names, e.g. "split".
    pub what: &'static str,
    pub given: String,
    /// The accepted values, in words.
    pub expected: String,
}

impl UnknownName {
    pub fn new(what: &'static str, given: &str, expected: impl Into<String>) -> UnknownName {
        UnknownName {
            what,
            given: given.to_string(),
            expected: expected.into(),
        }
    }

    /// The error for `given` among `names` ("one of: a, b, c").
    pub fn among(what: &'static str, given: &str, names: &[&str]) -> UnknownName {
        UnknownName::new(what, given, format!("one of: {}", names.join(", ")))
    }
}
