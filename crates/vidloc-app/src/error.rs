//! Errors of the application layer: each says what step failed and keeps the cause as its
//! source (printed once, by `{e:#}`).

use std::path::PathBuf;

/// What can go wrong in an end-to-end command.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The dataset could not be opened.
    #[error("opening dataset {}", path.display())]
    Dataset {
        /// Its root.
        path: PathBuf,
        /// Why.
        #[source]
        source: vidloc_data::DataError,
    },
    /// A trained run could not be loaded.
    #[error("loading trained run {}", path.display())]
    LoadRun {
        /// The run directory.
        path: PathBuf,
        /// Why.
        #[source]
        source: vidloc_nn::inference::InferenceError,
    },
    /// Training a network failed.
    #[error("training {}", run.display())]
    Train {
        /// The run directory.
        run: PathBuf,
        /// Why.
        #[source]
        source: vidloc_nn::train::TrainError,
    },
    /// The SCoRe Forest failed.
    #[error("{step} the SCoRe Forest")]
    Forest {
        /// `training` or `localizing with`.
        step: &'static str,
        /// Why.
        #[source]
        source: vidloc_forest::ForestError,
    },
    /// Rendering a synthetic scene failed.
    #[error("rendering {scene} into {}", dir.display())]
    Synth {
        /// The scene.
        scene: String,
        /// The output directory.
        dir: PathBuf,
        /// Why.
        #[source]
        source: vidloc_synth::SynthError,
    },
    /// The evaluation failed.
    #[error(transparent)]
    Eval(#[from] vidloc_eval::EvalError),
    /// A dataset step (check, summary, export, statistics, a frame source) failed.
    #[error(transparent)]
    Data(#[from] vidloc_data::DataError),
    /// A training configuration could not be read or is invalid.
    #[error(transparent)]
    Config(#[from] vidloc_nn::config::ConfigError),
    /// The compute device could not be selected.
    #[error(transparent)]
    Device(#[from] vidloc_nn::device::DeviceError),
    /// Applying a model to new frames failed.
    #[error(transparent)]
    Predict(#[from] vidloc_predict::PredictError),
    /// The service's settings are wrong.
    #[error(transparent)]
    Serve(#[from] vidloc_serve::ServeError),
    /// The service could not start or stopped with an error.
    #[error("cannot serve {}", run.display())]
    Serving {
        /// The run served.
        run: PathBuf,
        /// Why.
        #[source]
        source: vidloc_serve::ServeError,
    },
    /// The PyTorch side of the benchmark failed.
    #[error(transparent)]
    PeerBench(#[from] crate::bench::peer::PeerBenchError),
    /// A demo plan could not be read.
    #[error("demo plan {}", path.display())]
    Plan {
        /// The plan file (`<built-in>/…` for the built-in ones).
        path: PathBuf,
        /// Why.
        #[source]
        source: Box<toml::de::Error>,
    },
    /// The demo's background thread pool could not be started.
    #[error("starting the background thread pool")]
    ThreadPool(#[source] rayon::ThreadPoolBuildError),
    /// A file system operation failed.
    #[error("{}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The request is inconsistent (e.g. an unknown scene in a plan).
    #[error("{0}")]
    Invalid(String),
}

impl AppError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> AppError {
        AppError::Io {
            path: path.into(),
            source,
        }
    }
}
