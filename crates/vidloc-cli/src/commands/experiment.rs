//! `vidloc experiment`: the paper's experiments beyond Table 1. `window-length` evaluates a
//! trained VidLoc run with clips of several lengths T over the same test frames (the paper's
//! window-length figure) and writes the curve as CSV, Markdown and PNG.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use vidloc_app::experiment::window_length;
use vidloc_eval::window::window_markdown;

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
}

#[derive(Args)]
struct WindowLengthArgs {
    /// Run directory of a trained VidLoc model (written by `vidloc train`).
    #[arg(long)]
    run: PathBuf,
    /// Dataset root whose test split is evaluated.
    #[arg(long)]
    data: PathBuf,
    /// Window lengths T in frames, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,5,10,20,50,100,200")]
    lengths: Vec<usize>,
    /// Output directory for window_length.csv, window_length.md and window_length.png.
    #[arg(long, default_value = "out/window-length")]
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
    }
}
