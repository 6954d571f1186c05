//! `vidloc experiment`: the paper's experiments beyond Table 1. `window-length` evaluates a
//! trained VidLoc run with clips of several lengths T over the same test frames (the paper's
//! window-length figure) and writes the curve as CSV, Markdown and PNG; `trajectories` draws the
//! paper's RobotCar figures (see `vidloc_eval::trajectories`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};
use vidloc_data::Dataset;
use vidloc_eval::pipeline::{PoseRegressor, window_lengths};
use vidloc_eval::plots::{PlotStyle, plot_window_study};
use vidloc_eval::trajectories::{TrajectorySpec, trajectory_study};
use vidloc_eval::window::{window_markdown, write_window_csv};
use vidloc_eval::{WindowRow, write_string_atomic};

use super::eval::{LoadedRun, bar, device};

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
    #[arg(long)]
    run: PathBuf,
    /// Dataset root whose test split is evaluated (e.g. `vidloc synth --scene street`).
    #[arg(long)]
    data: PathBuf,
    /// Window lengths T in frames, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "10,20,50,100")]
    lengths: Vec<usize>,
    /// Window length of the error CDF and histogram.
    #[arg(long, default_value_t = 100)]
    distribution_at: usize,
    /// Output directory of the figures and CSV files.
    #[arg(long, default_value = "out/trajectories")]
    out: PathBuf,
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
}

/// Run `vidloc experiment`.
pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ExperimentCommand::WindowLength(a) => {
            let dataset =
                Dataset::open(&a.data).with_context(|| format!("opening dataset {}", a.data.display()))?;
            let run = LoadedRun::load(&a.run, &device())?;
            let (rows, notes) = window_length_study(&run, &dataset, &a.lengths, &a.out)?;
            for n in &notes {
                eprintln!("note: {n}");
            }
            print!("{}", window_markdown(&rows));
            eprintln!("wrote {}", a.out.display());
            Ok(ExitCode::SUCCESS)
        }
        ExperimentCommand::Trajectories(a) => {
            let dataset =
                Dataset::open(&a.data).with_context(|| format!("opening dataset {}", a.data.display()))?;
            let run = LoadedRun::load(&a.run, &device())?;
            let pb = bar(a.lengths.len() as u64, "window lengths");
            let study = trajectory_study(
                run.method_name(),
                &run,
                &dataset,
                &TrajectorySpec {
                    lengths: a.lengths,
                    distribution_at: a.distribution_at,
                },
                &a.out,
                &PlotStyle::detect(),
                |t| {
                    pb.set_message(format!("window length T={t}"));
                    pb.inc(1);
                },
            )?;
            pb.finish_and_clear();
            for n in &study.notes {
                eprintln!("note: {n}");
            }
            print!("{}", window_markdown(&study.rows));
            eprintln!("wrote {} files to {}", study.files.len(), a.out.display());
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// The study's files in `out`: `window_length.csv`, `.md` (with the notes) and `.png`.
pub fn window_length_study(
    model: &dyn PoseRegressor,
    dataset: &Dataset,
    lengths: &[usize],
    out: &Path,
) -> anyhow::Result<(Vec<WindowRow>, Vec<String>)> {
    if lengths.is_empty() {
        anyhow::bail!("--lengths: give at least one window length");
    }
    let pb = bar(lengths.len() as u64, "window lengths");
    let (rows, notes) = window_lengths(model, dataset, lengths, |t| {
        pb.set_message(format!("window length T={t}"));
        pb.inc(1);
    })?;
    pb.finish_and_clear();
    if rows.is_empty() {
        anyhow::bail!("no window length fits the test sequences: {}", notes.join("; "));
    }
    write_window_csv(&out.join("window_length.csv"), &rows)?;
    let mut md = window_markdown(&rows);
    for n in &notes {
        md += &format!("\nNote: {n}\n");
    }
    write_string_atomic(&out.join("window_length.md"), &md)?;
    plot_window_study(&out.join("window_length.png"), &rows, &PlotStyle::detect())?;
    Ok((rows, notes))
}
