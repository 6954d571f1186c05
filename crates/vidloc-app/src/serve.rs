//! `vidloc serve` as one call: read the token, check the settings, load the run on the service's
//! worker *before* binding (a bad `--window`, `--lag` or run is one error, and no port is ever
//! opened), then serve until SIGINT/SIGTERM ([`vidloc_serve::Service::run_until_signalled`]).

pub use vidloc_serve::{Limits, ServeConfig, Timeouts};

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use vidloc_forest::{LocalizeConfig, TemporalConfig};
use vidloc_nn::Device;
use vidloc_nn::inference::TrainedModel;
use vidloc_predict::ForestPredictOptions;
use vidloc_serve::{ServeError, ServedModel, Service};

use crate::AppError;

/// The token file's contents (surrounding whitespace trimmed).
pub fn read_token(path: &Path) -> Result<String, AppError> {
    let text = std::fs::read_to_string(path).map_err(|e| AppError::io(path, e))?;
    Ok(text.trim().to_string())
}

/// A positive, finite number of seconds given to `flag`.
pub fn seconds(flag: &str, value: f64) -> Result<Duration, AppError> {
    if !value.is_finite() || value <= 0.0 {
        return Err(AppError::Invalid(format!(
            "{flag} must be a positive number of seconds (got {value})"
        )));
    }
    Ok(Duration::from_secs_f64(value))
}

/// What `vidloc serve` serves.
pub enum Served {
    /// A run directory written by `vidloc train`, on `device`.
    Run { dir: PathBuf, device: Device },
    /// A SCoRe Forest model file (RGB-D frames), plain or with the temporal model, whose lag is
    /// the service's and whose motion prior the model recorded at training.
    Forest {
        path: PathBuf,
        localize: LocalizeConfig,
        temporal: Option<TemporalConfig>,
        /// Seed of every session's per-frame draws.
        seed: u64,
    },
}

impl Served {
    /// The run directory or model file.
    pub fn path(&self) -> &Path {
        match self {
            Served::Run { dir, .. } => dir,
            Served::Forest { path, .. } => path,
        }
    }
}

/// Loads what `served` names (on the service's worker thread).
fn load(served: Served, lag: usize) -> Result<ServedModel, ServeError> {
    match served {
        Served::Run { dir, device } => Ok(ServedModel::Network(TrainedModel::load(&dir, &device)?)),
        Served::Forest {
            path,
            localize,
            temporal,
            seed,
        } => {
            let forest = vidloc_forest::model_io::load(&path)?;
            let temporal = match temporal {
                None => None,
                Some(config) => {
                    let prior = forest.info.motion.ok_or_else(|| {
                        ServeError::Config(format!(
                            "{}: the model records no motion prior (trained by an older vidloc): \
                             retrain it with `vidloc forest train` to serve it with --temporal",
                            path.display()
                        ))
                    })?;
                    Some((
                        TemporalConfig {
                            lag: Some(lag),
                            ..config
                        },
                        prior,
                    ))
                }
            };
            let options = ForestPredictOptions {
                localize,
                seed,
                score: false,
                temporal,
            };
            Ok(ServedModel::Forest { forest, options })
        }
    }
}

/// Serves `served` with `config` until a signal; `on_listening` learns the address bound.
pub fn serve(
    served: Served,
    config: ServeConfig,
    on_listening: impl FnOnce(SocketAddr),
) -> Result<(), AppError> {
    config.validate()?;
    let path = served.path().to_path_buf();
    let lag = config.stream.lag;
    let load = Box::new(move || load(served, lag));
    let context = |source| AppError::Serving {
        run: path.clone(),
        source,
    };
    let service = Service::start(config, load).map_err(context)?;
    service.run_until_signalled(on_listening).map_err(context)
}
