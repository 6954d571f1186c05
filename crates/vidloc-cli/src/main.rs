//! `vidloc`: learned 6-DoF camera relocalization from video.
//!
//! The binary is thin: it parses arguments, calls into the library crates and prints an error
//! once. Each subcommand lives in its own module under `commands/`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod commands;

/// Learned 6-DoF camera relocalization from video: VidLoc, PoseNet and their baselines.
#[derive(Parser)]
#[command(name = "vidloc", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Synth(commands::synth::SynthArgs),
    Demo(commands::demo::DemoArgs),
    Eval(commands::eval::EvalArgs),
    Experiment(commands::experiment::ExperimentArgs),
    Dataset(commands::dataset::DatasetArgs),
    Forest(commands::forest::ForestArgs),
    Bench(commands::bench::BenchArgs),
    Train(commands::train::TrainArgs),
}

fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Synth(args) => commands::synth::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Eval(args) => commands::eval::run(args),
        Command::Experiment(args) => commands::experiment::run(args),
        Command::Dataset(args) => commands::dataset::run(args),
        Command::Forest(args) => commands::forest::run(args),
        Command::Bench(args) => commands::bench::run(args),
        Command::Train(args) => commands::train::run(args),
    }
}

fn main() -> ExitCode {
    match run() {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
