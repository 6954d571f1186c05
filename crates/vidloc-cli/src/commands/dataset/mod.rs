//! `vidloc dataset`: detect a dataset's layout, summarise it, validate every file, measure the
//! loader, list and clean its caches, write the training pose statistics, and export it as TUM
//! RGB-D folders (the work is in `vidloc_app::dataset`).

mod bench_load;
mod cache;
mod source;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use vidloc_app::dataset::{Dataset, PoseStats, Split, check, export_tum, summarize};

use bench_load::BenchLoadArgs;
use cache::CacheArgs;
use source::DataArgs;

/// Inspect and validate datasets (7-Scenes, Cambridge Landmarks, TUM RGB-D, Oxford RobotCar,
/// synthetic scenes, COLMAP text models, transforms.json).
#[derive(Args)]
pub struct DatasetArgs {
    #[command(subcommand)]
    command: DatasetCommand,
}

#[derive(Subcommand)]
enum DatasetCommand {
    /// Validate every file (poses, list lines, image headers, depth bit depth); list every
    /// problem with file, line and reason; exit 1 if there is any.
    Check(DataArgs),
    /// Print layout, frames per split and sequence, image sizes, lens and spatial extent (no
    /// deep validation).
    Info(DataArgs),
    /// Measure loader throughput in frames/s: a first pass that decodes every frame and writes
    /// the cache, a pass reading the cache file, and an epoch from the loaded store.
    BenchLoad(BenchLoadArgs),
    /// List the cache directory's decoded frames and backbone features (split, resolution, size;
    /// current, stale, orphaned or partial) and, with --clean, remove what no run can read again.
    Cache(CacheArgs),
    /// Compute translation mean/std over the training split and write them as JSON.
    PoseStats(PoseStatsArgs),
    /// Write the dataset in another layout: `--format tum` gives one TUM RGB-D folder per split
    /// (depth 5000 units per metre, 0 = no reading) plus scene.json and split files.
    Export(ExportArgs),
}

/// Layouts `vidloc dataset export` writes.
#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportFormat {
    /// TUM RGB-D folders (rgb.txt, depth.txt, groundtruth.txt, rgb/, depth/).
    Tum,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    dataset: DataArgs,
    /// Output layout.
    #[arg(long, value_enum)]
    format: ExportFormat,
    /// Output directory (must not exist; written as OUT.partial and renamed when complete).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
}

#[derive(Args)]
struct PoseStatsArgs {
    #[command(flatten)]
    dataset: DataArgs,
    /// Output JSON file ({"mean": [x, y, z], "std": [x, y, z]}, metres).
    #[arg(long, value_name = "FILE", short_alias = 'o', alias = "out")]
    output: PathBuf,
}

/// Runs a `vidloc dataset` subcommand.
pub fn run(args: DatasetArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        DatasetCommand::Check(a) => run_check(&a),
        DatasetCommand::Info(a) => {
            let ds = Dataset::open_with(&a.dir(), &a.options()?)?;
            out!("{}", summarize(&ds).render());
            Ok(ExitCode::SUCCESS)
        }
        DatasetCommand::BenchLoad(a) => bench_load::run(&a),
        DatasetCommand::Cache(a) => cache::run(&a),
        DatasetCommand::Export(a) => {
            let ds = Dataset::open_with(&a.dataset.dir(), &a.dataset.options()?)?;
            let ExportFormat::Tum = a.format;
            out!("{}", export_tum(&ds, &a.out)?.render());
            Ok(ExitCode::SUCCESS)
        }
        DatasetCommand::PoseStats(a) => {
            let ds = Dataset::open_with(&a.dataset.dir(), &a.dataset.options()?)?;
            let stats = PoseStats::from_dataset(&ds)?;
            stats.save(&a.output)?;
            outln!("{}", stats.describe(ds.frame_count(Split::Train), &a.output));
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// `check`: problems are what it is there to find (listed on stdout, exit 1); a path that is not
/// there at all is an error of the command (exit 2), as for every other command.
fn run_check(a: &DataArgs) -> anyhow::Result<ExitCode> {
    let dir = a.dir();
    if !dir.exists() {
        anyhow::bail!("{}: no such file or directory", dir.display());
    }
    // A dataset that cannot even be scanned is one problem: its one line, exit 1.
    let report = match check(&dir, &a.options()?) {
        Ok(report) => report,
        Err(e) => {
            eprintln!("error: {:#}", anyhow::Error::from(e));
            return Ok(ExitCode::FAILURE);
        }
    };
    out!("{}", report.render());
    let problems = report.problems.len();
    if problems == 0 {
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!("error: {problems} problem(s) in {}", dir.display());
    Ok(ExitCode::FAILURE)
}
