//! `vidloc train` as one call: the training loop of `vidloc-nn`, then the run's `curves.png`
//! (training loss and validation medians against steps, drawn by `vidloc-eval`'s plots) beside
//! its `metrics.jsonl`.

use std::path::{Path, PathBuf};

pub use vidloc_nn::config::TrainConfig;
pub use vidloc_nn::train::{EpochMetrics, TrainOptions, TrainOutcome};

use vidloc_eval::plots::{CurvePoint, PlotStyle, plot_training_curves};
use vidloc_nn::Device;
use vidloc_nn::train::{checkpoint, train};

use crate::AppError;

/// `vidloc train`'s arguments.
#[derive(Debug, Clone, Default)]
pub struct TrainRequest {
    /// The TOML configuration; optional with `resume` (then `RUN_DIR/config.toml`).
    pub config: Option<PathBuf>,
    /// `KEY=VALUE` overrides, applied in order.
    pub overrides: Vec<String>,
    /// Dataset root overriding `data.path`.
    pub data: Option<PathBuf>,
    /// The run directory (default `runs/<config file stem>`).
    pub out: Option<PathBuf>,
    /// Continue the run from its last checkpoint.
    pub resume: bool,
    /// Decoded-frame cache directory.
    pub cache_dir: Option<PathBuf>,
}

/// Resolves the run directory and the configuration of `request`, then trains
/// ([`train_run`]). Returns the run directory and the outcome.
pub fn train_request(request: &TrainRequest, device: &Device) -> Result<(PathBuf, TrainOutcome), AppError> {
    let run_dir = match (&request.out, &request.config) {
        (Some(out), _) => out.clone(),
        (None, Some(config)) => {
            let stem = config
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or("run".into());
            PathBuf::from("runs").join(stem)
        }
        (None, None) => {
            return Err(AppError::Invalid(
                "give --config FILE (or --out RUN_DIR --resume)".into(),
            ));
        }
    };
    let mut overrides = request.overrides.clone();
    if let Some(data) = &request.data {
        let path = data.to_string_lossy().replace('\\', "\\\\").replace('"', "\\\"");
        overrides.push(format!("data.path=\"{path}\""));
    }
    let config_file = match (&request.config, request.resume) {
        (Some(file), _) => file.clone(),
        (None, true) => run_dir.join(checkpoint::CONFIG_FILE),
        (None, false) => return Err(AppError::Invalid("give --config FILE".into())),
    };
    let config = TrainConfig::load_for_training(&config_file, &overrides)?;
    crate::progress::detail(format_args!(
        "training {:?} from {} into {}",
        config.model.kind,
        config_file.display(),
        run_dir.display()
    ));
    let options = TrainOptions {
        run_dir: run_dir.clone(),
        resume: request.resume,
        progress: !crate::progress::is_quiet(),
        cache_dir: request.cache_dir.clone(),
        stop: None,
    };
    let outcome = train_run(config, &options, device)?;
    Ok((run_dir, outcome))
}

/// The figure's file name in a run directory.
pub const CURVES_FILE: &str = "curves.png";

/// Trains `config` into `options.run_dir` and draws its curves.
pub fn train_run(
    config: TrainConfig,
    options: &TrainOptions,
    device: &Device,
) -> Result<TrainOutcome, AppError> {
    let outcome = train(config, options, device).map_err(|source| AppError::Train {
        run: options.run_dir.clone(),
        source,
    })?;
    write_curves(&options.run_dir, &outcome.epochs)?;
    Ok(outcome)
}

/// Draws `RUN_DIR/curves.png` from the epochs' metrics (steps from `metrics.jsonl`; files written
/// before steps were recorded are drawn against epochs).
pub fn write_curves(run_dir: &Path, epochs: &[EpochMetrics]) -> Result<PathBuf, AppError> {
    let points: Vec<CurvePoint> = epochs
        .iter()
        .map(|m| CurvePoint {
            step: if m.steps > 0 { m.steps } else { m.epoch } as f64,
            train_loss: m.train_loss,
            val_translation: m.val_median_translation_m,
            val_rotation_deg: m.val_median_rotation_deg,
        })
        .collect();
    let path = run_dir.join(CURVES_FILE);
    plot_training_curves(&path, &points, &PlotStyle::detect())?;
    Ok(path)
}
