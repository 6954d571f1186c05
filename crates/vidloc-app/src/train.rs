//! `vidloc train` as one call: the training loop of `vidloc-nn`, then the run's `curves.png`
//! (training loss and validation medians against steps, drawn by `vidloc-eval`'s plots) beside
//! its `metrics.jsonl`.

use std::path::{Path, PathBuf};

use vidloc_eval::plots::{CurvePoint, PlotStyle, plot_training_curves};
use vidloc_nn::Device;
use vidloc_nn::config::TrainConfig;
use vidloc_nn::train::{EpochMetrics, TrainOptions, TrainOutcome, train};

use crate::AppError;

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
