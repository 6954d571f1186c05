//! `vidloc demo`: the whole paper in one command, with no data to download (see
//! `vidloc_app::demo`). The plan is data: `configs/demo/full.toml` (or `quick.toml` with
//! `--quick`), or a copy of it given with `--plan`.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::demo::{DemoRequest, PlanFile, run_demo};
use vidloc_app::synth::SceneChoice;

use super::device::DeviceArgs;

/// Render the synthetic scenes, train PoseNet/VidLoc/mixture VidLoc and the SCoRe Forest,
/// evaluate every method and write report.md (the README's main command).
#[derive(Args)]
pub struct DemoArgs {
    /// Output directory (datasets, runs, figures, metrics.json, table.md, report.md).
    #[arg(short, long, value_name = "DIR", default_value = "out/demo")]
    out: PathBuf,
    /// A smaller, faster demo (about a minute on two cores) for smoke tests: fewer and
    /// shorter sequences, smaller images, fewer epochs (`configs/demo/quick.toml`). Its numbers
    /// are not the paper's claims.
    #[arg(long, conflicts_with = "plan")]
    quick: bool,
    /// The demo's plan (sizes, epochs, hyper-parameters): a TOML file laid out like
    /// `configs/demo/full.toml`, the built-in default.
    #[arg(long, value_name = "FILE")]
    plan: Option<PathBuf>,
    /// Seed of scene rendering, training and evaluation.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Scenes to run, comma separated: `room`, `aliased` and `street` (the outdoor route in the
    /// RobotCar layout, with the paper's trajectory figures; not run unless named).
    #[arg(long, value_delimiter = ',', default_value = "room,aliased")]
    scenes: Vec<SceneChoice>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Run `vidloc demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<ExitCode> {
    let plan = match &args.plan {
        Some(file) => PlanFile::read(file)?,
        None => PlanFile::builtin(args.quick)?,
    };
    let device = args.device.select()?.device;
    let request = DemoRequest {
        out: args.out,
        plan,
        quick: args.quick,
        seed: args.seed,
        scenes: args.scenes,
    };
    out!("{}", run_demo(&request, &device)?);
    Ok(ExitCode::SUCCESS)
}
