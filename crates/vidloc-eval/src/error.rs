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
    /// A model (seen through the [`protocol`](crate::protocol) traits) failed to give its
    /// estimates; `context` says what was asked of it.
    #[error("{context}")]
    Model {
        /// What the model was asked for (e.g. "predicting sequence seq-03").
        context: String,
        /// The model's own error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// Evaluating one trained run failed.
    #[error("evaluating {} on {dataset}", run.display())]
    Run {
        /// The run directory.
        run: PathBuf,
        /// The dataset's name.
        dataset: String,
        /// What went wrong.
        #[source]
        source: Box<EvalError>,
    },
}

impl EvalError {
    /// Wrap an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> EvalError {
        EvalError::Io {
            path: path.into(),
            source,
        }
    }

    /// Wrap a model's error with what it was asked for.
    pub fn model(
        context: impl Into<String>,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> EvalError {
        EvalError::Model {
            context: context.into(),
            source: Box::new(source),
        }
    }
}
