//! Errors of the evaluation crate. Every variant that concerns a file names it.

use std::path::PathBuf;

/// What can go wrong while evaluating or writing results.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A file could be read but its content is malformed.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// Serialising JSON failed.
    #[error("{path}: cannot serialise JSON: {source}")]
    Json {
        /// The file being written.
        path: PathBuf,
        /// The underlying error.
        source: serde_json::Error,
    },
    /// Drawing a plot failed.
    #[error("{path}: cannot draw plot: {message}")]
    Plot {
        /// The PNG being drawn.
        path: PathBuf,
        /// What the plotting library reported.
        message: String,
    },
    /// The inputs of a computation are inconsistent (e.g. a spline over unsorted times).
    #[error("{0}")]
    Invalid(String),
}

impl EvalError {
    /// Wrap an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> EvalError {
        EvalError::Io {
            path: path.into(),
            source,
        }
    }
}
