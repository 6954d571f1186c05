//! `vidloc eval`: evaluate trained runs on a dataset's test split and write every output of
//! `vidloc-eval`'s protocol (see `vidloc_eval::protocol`): per-frame TUM pose logs, the
//! per-frame error CSV, `metrics.json`, the Table-1-style `table.md`, figures and `report.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use vidloc_app::eval::{AUTO_WINDOWS, EvalOptions, EvalRequest, evaluate};

use super::device::DeviceArgs;

/// Evaluate trained runs on a dataset's test split: pose logs, error CSV, metrics.json,
/// table.md, figures and report.md.
#[derive(Args)]
pub struct EvalArgs {
    /// Run directory written by `vidloc train` (repeat for several models: PoseNet, VidLoc,
    /// VidLoc with mixture output).
    #[arg(long = "run", required = true, value_name = "DIR")]
    runs: Vec<PathBuf>,
    /// Dataset root (any layout `vidloc dataset info` reads); its test split is evaluated.
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Output directory.
    #[arg(short, long, value_name = "DIR", default_value = "out/eval")]
    out: PathBuf,
    /// MC-dropout samples per frame for Bayesian PoseNet (0: leave Bayesian PoseNet out).
    #[arg(long, default_value_t = 20)]
    mc_samples: usize,
    /// Seed of the MC-dropout passes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Window length T for VidLoc runs: a number, or `auto` to choose it among 10, 20, 50, 100
    /// and 200 on the VidLoc run's held-out validation frames (never the test split), as `vidloc
    /// demo` does. Default: each run's training clip length.
    #[arg(long, value_parser = parse_window)]
    window: Option<WindowArg>,
    /// Another method's TUM pose logs, `NAME=DIR` with one `DIR/<sequence>.txt` per test
    /// sequence (e.g. from `vidloc forest eval`); frames missing from a log count as "no estimate".
    #[arg(long = "poses", value_name = "NAME=DIR")]
    poses: Vec<String>,
    /// Add the trivial baseline: the mean training pose for every test frame.
    #[arg(long)]
    mean_pose: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

/// `--window`: a fixed length or `auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum WindowArg {
    Fixed(usize),
    Auto,
}

fn parse_window(text: &str) -> anyhow::Result<WindowArg> {
    if text == "auto" {
        return Ok(WindowArg::Auto);
    }
    match text.parse::<usize>() {
        Ok(t) if t >= 1 => Ok(WindowArg::Fixed(t)),
        _ => anyhow::bail!("expected a window length ≥ 1 or `auto`, got {text:?}"),
    }
}

/// `NAME=DIR` → (name, directory).
fn parse_poses(spec: &str) -> anyhow::Result<(String, PathBuf)> {
    spec.split_once('=')
        .map(|(name, dir)| (name.to_string(), PathBuf::from(dir)))
        .with_context(|| format!("--poses {spec:?}: expected NAME=DIR"))
}

/// Run `vidloc eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    let poses = args
        .poses
        .iter()
        .map(|p| parse_poses(p))
        .collect::<anyhow::Result<_>>()?;
    let device = args.device.select()?.device;
    let request = EvalRequest {
        runs: args.runs,
        data: args.data,
        out: args.out,
        poses,
        options: EvalOptions {
            mc_samples: args.mc_samples,
            window: match args.window {
                Some(WindowArg::Fixed(t)) => Some(t),
                _ => None,
            },
            seed: args.seed,
        },
        window_candidates: match args.window {
            Some(WindowArg::Auto) => AUTO_WINDOWS.to_vec(),
            _ => Vec::new(),
        },
        mean_pose: args.mean_pose,
    };
    let table = evaluate(&request, &device)?;
    out!("{table}");
    eprintln!("wrote {}", request.out.display());
    Ok(ExitCode::SUCCESS)
}
