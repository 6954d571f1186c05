//! The one error type of the crate. Display is one line and names the path where there is one.

use std::path::{Path, PathBuf};

/// Why a synthetic scene could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
    /// The output directory cannot be used.
    #[error("{}: {reason}", path.display())]
    Output { path: PathBuf, reason: String },
    /// The operating system refused a file operation.
    #[error("{}: {error}", path.display())]
    Io { path: PathBuf, error: std::io::Error },
    /// Writing a frame or split file failed.
    #[error(transparent)]
    Data(#[from] vidloc_data::DataError),
    /// No trajectory satisfying the scene's constraints was found.
    #[error("trajectory planning failed: {0}")]
    Trajectory(String),
}

impl SynthError {
    pub(crate) fn io(path: &Path, error: std::io::Error) -> SynthError {
        SynthError::Io {
            path: path.to_path_buf(),
            error,
        }
    }
    pub(crate) fn output(path: &Path, reason: impl Into<String>) -> SynthError {
        SynthError::Output {
            path: path.to_path_buf(),
            reason: reason.into(),
        }
    }
}
