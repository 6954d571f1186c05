//! `vidloc experiment`: the paper's experiments beyond Table 1. `window-length` evaluates a
//! trained VidLoc run with clips of several lengths T over the same test frames (the paper's
//! window-length figure) and writes the curve as CSV, Markdown and PNG; `trajectories` draws the
//! paper's RobotCar figures (see `vidloc_eval::trajectories`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use vidloc_app::experiment::{TrajectorySpec, trajectories, window_length, window_markdown};

use super::device::DeviceArgs;

/// Run one of the paper's experiments on a trained model.
#[derive(Args)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    command: ExperimentCommand,
}

#[derive(Subcommand)]
enum ExperimentCommand {
    /// Localization error against the clip length T, averaged over the same test frames for
    /// every T (lengths longer than a test sequence are skipped with a note).
    WindowLength(WindowLengthArgs),
    /// The paper's RobotCar figures: VidLoc's trajectories at several T over the ground truth
    /// (one top view per test sequence) and the error CDF + histogram at the longest T, each
    /// with its CSV.
    Trajectories(TrajectoriesArgs),
}

#[derive(Args)]
struct TrajectoriesArgs {
    /// Run directory of a trained VidLoc model (written by `vidloc train`).
    #[arg(long, value_name = "DIR")]
    run: PathBuf,
    /// Dataset root whose test split is evaluated (e.g. `vidloc synth --scene street`).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Window lengths T in frames, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "10,20,50,100")]
    lengths: Vec<usize>,
    /// Window length of the error CDF and histogram.
    #[arg(long, default_value_t = 100)]
    distribution_at: usize,
    /// Output directory of the figures and CSV files.
    #[arg(short, long, value_name = "DIR", default_value = "out/trajectories")]
    out: PathBuf,
    #[command(flatten)]
    device: DeviceArgs,
}

#[derive(Args)]
struct WindowLengthArgs {
    /// Run directory of a trained VidLoc model (written by `vidloc train`).
    #[arg(long, value_name = "DIR")]
    run: PathBuf,
    /// Dataset root whose test split is evaluated.
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Window lengths T in frames, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,5,10,20,50,100,200")]
    lengths: Vec<usize>,
    /// Output directory for window_length.csv, window_length.md and window_length.png.
    #[arg(short, long, value_name = "DIR", default_value = "out/window-length")]
    out: PathBuf,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Run `vidloc experiment`.
pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ExperimentCommand::WindowLength(a) => {
            let device = a.device.select()?.device;
            let study = window_length(&a.run, &a.data, &a.lengths, &a.out, &device)?;
            for n in &study.notes {
                eprintln!("note: {n}");
            }
            out!("{}", window_markdown(&study.rows));
            eprintln!("wrote {}", a.out.display());
            Ok(ExitCode::SUCCESS)
        }
        ExperimentCommand::Trajectories(a) => {
            let device = a.device.select()?.device;
            let spec = TrajectorySpec {
                lengths: a.lengths,
                distribution_at: a.distribution_at,
            };
            let study = trajectories(&a.run, &a.data, &spec, &a.out, &device)?;
            for n in &study.notes {
                eprintln!("note: {n}");
            }
            out!("{}", window_markdown(&study.rows));
            eprintln!("wrote {} files to {}", study.files.len(), a.out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}
