//! `vidloc train`: train PoseNet or VidLoc from a TOML configuration into a run directory
//! (config.toml, pose_stats.json, metrics.jsonl, train.log, checkpoints/{last,best}); see
//! `vidloc_nn::config` for the keys and `vidloc_nn::train` for the loop.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_nn::config::TrainConfig;
use vidloc_nn::train::{TrainOptions, checkpoint};

use super::device::DeviceArgs;

/// Train a relocalisation network (posenet, vidloc or vidloc-mdn) with Adam; validation after
/// every epoch, checkpoints written atomically, resumable.
#[derive(Args)]
pub struct TrainArgs {
    /// TOML configuration (keys: seed, [model], [data], [clip], [train], [augment]; unknown keys
    /// are errors). Optional with --resume, which reads RUN_DIR/config.toml.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override a configuration key, e.g. `--set train.epochs=3 --set model.kind=posenet`; the
    /// value is parsed as TOML (a bare word is a string). Repeatable, applied in order.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Dataset root; overrides `data.path`.
    #[arg(long)]
    data: Option<PathBuf>,
    /// Run directory to create (default: runs/<config file name without extension>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in --out from its last checkpoint (weights and optimizer state); the
    /// epochs already in metrics.jsonl are kept, an interrupted epoch is repeated (a run killed
    /// before its first checkpoint starts again from epoch 1).
    #[arg(long)]
    resume: bool,
    /// Decoded-frame cache directory (default: <dataset>/.vidloc-cache).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// No progress bars or log echo on stderr (train.log is still written).
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let run_dir = match (&args.out, &args.config) {
        (Some(out), _) => out.clone(),
        (None, Some(config)) => {
            let stem = config
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or("run".into());
            PathBuf::from("runs").join(stem)
        }
        (None, None) => anyhow::bail!("give --config FILE (or --out RUN_DIR --resume)"),
    };
    let mut overrides = args.set.clone();
    if let Some(data) = &args.data {
        let path = data.to_string_lossy().replace('\\', "\\\\").replace('"', "\\\"");
        overrides.push(format!("data.path=\"{path}\""));
    }
    let config_file = match (&args.config, args.resume) {
        (Some(file), _) => file.clone(),
        (None, true) => run_dir.join(checkpoint::CONFIG_FILE),
        (None, false) => anyhow::bail!("give --config FILE"),
    };
    let config = TrainConfig::load_for_training(&config_file, &overrides)?;
    let selected = args.device.select()?;
    let options = TrainOptions {
        run_dir: run_dir.clone(),
        resume: args.resume,
        progress: !args.quiet,
        cache_dir: args.cache,
        stop: None,
    };
    let outcome = vidloc_app::train::train_run(config, &options, &selected.device)?;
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
