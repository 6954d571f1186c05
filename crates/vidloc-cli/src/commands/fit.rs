//! `vidloc fit`: own data in one command — PoseNet and VidLoc on frozen ImageNet features,
//! trained, evaluated, ready for `predict` and `serve` ([`vidloc_app::fit`]).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::fit::{FitRequest, fit};

use super::device::DeviceArgs;

/// Train PoseNet and VidLoc (and VidLoc RGB-D where the data has depth) on a dataset with the
/// shipped frozen-feature recipes, evaluate them on its test split beside the mean training pose
/// and the smoothing baseline, and print the table. Needs the pretrained weights
/// (scripts/fetch-weights.sh) and a test split (split.txt for COLMAP / transforms.json data).
/// Running it again continues what is unfinished.
#[derive(Args)]
pub struct FitArgs {
    /// Dataset root (any layout `vidloc dataset info` reads).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Output directory: OUT/{posenet,vidloc,vidloc-rgbd}/ runs, OUT/eval/, OUT/fit.md, OUT/fit.json.
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Override a key of every recipe, e.g. `--set seed=1` (as `vidloc train --set`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Decoded-frame and feature cache directory (default: <dataset>/.vidloc-cache).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

pub fn run(args: FitArgs) -> anyhow::Result<ExitCode> {
    let device = args.device.select()?.device;
    let request = FitRequest {
        data: args.data,
        out: args.out,
        progress: !vidloc_app::progress::is_quiet(),
        cache_dir: args.cache,
        overrides: args.set,
    };
    let summary = fit(&request, &device)?;
    outln!("{}", summary.table.trim_end());
    outln!();
    for run in &summary.runs {
        outln!(
            "{}: {} epochs, {} Adam steps, trained in {:.1} s ({})",
            run.name,
            run.epochs,
            run.steps,
            run.train_seconds,
            run.dir.display()
        );
    }
    eprintln!("wrote {}", request.out.join("fit.md").display());
    Ok(ExitCode::SUCCESS)
}
