//! The crate's one error type: every variant names the file, so that a user can open it.

use std::path::{Path, PathBuf};

/// Why an image file could not be read or decoded.
///
/// Display is one line, `<path>: <reason>`.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The operating system refused to read the file.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    /// The file cannot be decoded, is over the pixel limit, or has the wrong pixel format.
    #[error("{}: {reason}", path.display())]
    Image { path: PathBuf, reason: String },
}

impl ImageError {
    pub fn io(path: &Path, error: std::io::Error) -> ImageError {
        ImageError::Io {
            path: path.to_path_buf(),
            error,
        }
    }

    pub fn image(path: &Path, reason: impl Into<String>) -> ImageError {
        ImageError::Image {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            ImageError::Io { path, .. } | ImageError::Image { path, .. } => path,
        }
    }
}
