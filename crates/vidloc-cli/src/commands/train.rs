//! `vidloc train`: train PoseNet or VidLoc from a TOML configuration into a run directory
//! (config.toml, pose_stats.json, metrics.jsonl, train.log, checkpoints/{last,best}); see
//! `vidloc_nn::config` for the keys and `vidloc_nn::train` for the loop.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::train::{TrainRequest, train_request};

use super::device::DeviceArgs;

/// Train a relocalisation network (posenet, vidloc or vidloc-mdn) with Adam; validation after
/// every epoch, checkpoints written atomically, resumable.
#[derive(Args)]
pub struct TrainArgs {
    /// TOML configuration (keys: seed, [model], [data], [clip], [train], [augment]; unknown keys
    /// are errors). Optional with --resume, which reads RUN_DIR/config.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Override a configuration key, e.g. `--set train.epochs=3 --set model.kind=posenet`; the
    /// value is parsed as TOML (a bare word is a string). Repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Dataset root; overrides `data.path`.
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Run directory to create (default: runs/<config file name without extension>).
    #[arg(short, long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Continue the run in --out from its last checkpoint (weights and optimizer state); the
    /// epochs already in metrics.jsonl are kept, an interrupted epoch is repeated (a run killed
    /// before its first checkpoint starts again from epoch 1).
    #[arg(long)]
    resume: bool,
    /// Decoded-frame cache directory (default: <dataset>/.vidloc-cache).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let selected = args.device.select()?;
    let request = TrainRequest {
        config: args.config,
        overrides: args.set,
        data: args.data,
        out: args.out,
        resume: args.resume,
        cache_dir: args.cache,
    };
    let (run_dir, outcome) = train_request(&request, &selected.device)?;
    if let Some(last) = outcome.epochs.last() {
        let validated = match (last.val_median_translation_m, last.val_median_rotation_deg) {
            (Some(t), Some(r)) => format!("validation median {t:.3} m / {r:.2}°"),
            _ => "no validation (data.validation = \"none\")".to_string(),
        };
        outln!(
            "trained {} epochs into {}: final loss {:.5}, {validated}",
            last.epoch,
            run_dir.display(),
            last.train_loss,
        );
    }
    Ok(ExitCode::SUCCESS)
}
