//! `vidloc`: learned 6-DoF camera relocalization from video.
//!
//! The binary is thin: it parses arguments, calls into the library crates and prints an error
//! once. Each subcommand lives in its own module under `commands/`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// `print!` that returns the write error instead of panicking (a closed stdout, e.g. `| head`,
/// ends the command quietly, see [`main`]).
macro_rules! out {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        write!(std::io::stdout().lock(), $($arg)*)?
    }};
}

/// `println!` that returns the write error instead of panicking.
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?
    }};
}

mod commands;
mod deprecated;

/// mimalloc reuses freed tensor buffers in-process; see the workspace `Cargo.toml` for the
/// measurement that chose it.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (the enum's position in `mimalloc.h`, v3).
const MI_OPTION_PURGE_DELAY: libmimalloc_sys::mi_option_t = 15;

/// Freed memory stays with the process instead of going back to the kernel after 10 ms: every
/// training step frees and re-allocates the same few hundred MB of activations, and handing
/// them back meant the kernel zeroed fresh pages each step (`clear_page_erms` held ~30 % of a
/// small-CNN training step's samples under `perf`). The resident size stays at its peak, as with
/// PyTorch's caching allocator.
#[allow(unsafe_code)]
fn keep_freed_memory() {
    // SAFETY: `mi_option_set` only stores an integer option; any value is valid for
    // `purge_delay` (-1 = never purge), and it is called before any other thread exists.
    unsafe { libmimalloc_sys::mi_option_set(MI_OPTION_PURGE_DELAY, -1) };
}

/// Learned 6-DoF camera relocalization from video: VidLoc, PoseNet and their baselines.
///
/// Datasets are `--data DIR`, trained runs `--run DIR`, forest models `--model FILE`, output
/// directories `-o/--out DIR` and single output files `--output FILE`, in every command.
#[derive(Parser)]
#[command(name = "vidloc", version, about, max_term_width = 100)]
struct Cli {
    /// No progress bars or log echo on stderr (results, warnings and errors still print).
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Detail lines on stderr: what each step resolved (configs, devices, files) and from where.
    #[arg(short, long, global = true)]
    verbose: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a synthetic scene: indoor rooms (7-Scenes layout) or a street (RobotCar layout).
    Synth(commands::synth::SynthArgs),
    /// The whole pipeline on built-in synthetic scenes: render, train, evaluate, report.
    Demo(commands::demo::DemoArgs),
    /// Evaluate trained runs on a dataset: pose logs, error CSV, metrics.json, Table 1, plots.
    Eval(commands::eval::EvalArgs),
    /// The paper's experiments: error against window length, RobotCar trajectory figures.
    Experiment(commands::experiment::ExperimentArgs),
    /// Inspect, validate and export datasets (7-Scenes, Cambridge, TUM RGB-D, RobotCar, COLMAP,
    /// transforms.json, synthetic scenes).
    Dataset(commands::dataset::DatasetArgs),
    /// SCoRe Forest baseline: scene-coordinate regression forest + preemptive RANSAC (RGB-D).
    Forest(commands::forest::ForestArgs),
    /// Time the reference workloads and compare with PyTorch in the same run.
    Bench(commands::bench::BenchArgs),
    /// Train PoseNet or VidLoc from a TOML config.
    Train(commands::train::TrainArgs),
    /// Own data in one command: train PoseNet and VidLoc, evaluate, print the table.
    Fit(commands::fit::FitArgs),
    /// Apply a trained run to new frames (folder, list, sequence, stdin): poses + uncertainty.
    Predict(commands::predict::PredictArgs),
    /// Serve a trained run over HTTP: sessions of camera frames in, poses out.
    Serve(commands::serve::ServeArgs),
    /// Print a shell completion script (e.g. `vidloc completions bash > ~/.local/share/bash-completion/completions/vidloc`).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
}

fn run() -> anyhow::Result<ExitCode> {
    deprecated::warn(std::env::args_os());
    let cli = Cli::parse();
    vidloc_app::progress::set_quiet(cli.quiet);
    vidloc_app::progress::set_verbose(cli.verbose);
    match cli.command {
        Command::Synth(args) => commands::synth::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Experiment(args) => commands::experiment::run(args),
        Command::Dataset(args) => commands::dataset::run(args),
        Command::Forest(args) => commands::forest::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Train(args) => commands::train::run(args),
        Command::Fit(args) => commands::fit::run(args),
        Command::Predict(args) => commands::predict::run(args),
        Command::Serve(args) => commands::serve::run(args),
        Command::Completions { shell } => {
            let mut out = Vec::new();
            clap_complete::generate(
                shell,
                &mut <Cli as clap::CommandFactory>::command(),
                "vidloc",
                &mut out,
            );
            out!("{}", String::from_utf8_lossy(&out));
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// Exit status when the command could not do its job (bad usage, bad input, a failed step);
/// 1 is reserved for "ran fine, found problems" (`dataset check`), as clap's usage errors are 2.
const EXIT_ERROR: u8 = 2;

/// Whether `e` comes from writing to a closed stdout (the reader, e.g. `head`, has gone).
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn main() -> ExitCode {
    keep_freed_memory();
    match run() {
        Ok(code) => code,
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_ERROR)
        }
    }
}
