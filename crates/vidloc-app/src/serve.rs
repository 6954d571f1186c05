//! `vidloc serve` as one call: read the token, check the settings, load the run on the service's
//! worker *before* binding (a bad `--window`, `--lag` or run is one error, and no port is ever
//! opened), then serve until SIGINT/SIGTERM ([`vidloc_serve::Service::run_until_signalled`]).

pub use vidloc_serve::{Limits, ServeConfig, Timeouts};

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use vidloc_nn::Device;
use vidloc_nn::inference::TrainedModel;
use vidloc_serve::Service;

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

/// Serves the run at `run` with `config` until a signal; `on_listening` learns the address bound.
pub fn serve(
    run: &Path,
    config: ServeConfig,
    device: Device,
    on_listening: impl FnOnce(SocketAddr),
) -> Result<(), AppError> {
    config.validate()?;
    let dir: PathBuf = run.to_path_buf();
    let load = Box::new(move || TrainedModel::load(&dir, &device));
    let context = |source| AppError::Serving {
        run: run.to_path_buf(),
        source,
    };
    let service = Service::start(config, load).map_err(context)?;
    service.run_until_signalled(on_listening).map_err(context)
}
