//! `vidloc forest`: the SCoRe Forest baseline (Shotton et al., CVPR 2013) on any RGB-D dataset
//! the data crate reads (7-Scenes, synthetic scenes, TUM RGB-D): `train` writes a model file,
//! `eval` relocalizes every frame of a split and writes the shared evaluation outputs.

mod eval;
mod localize;
mod train;

use std::process::ExitCode;

use clap::{Args, Subcommand};

pub(super) use localize::{LocalizeArgs, TemporalArgs};

/// Train and evaluate the SCoRe Forest baseline (scene-coordinate regression forest + preemptive
/// RANSAC, from RGB-D frames).
#[derive(Args)]
pub struct ForestArgs {
    #[command(subcommand)]
    command: ForestCommand,
}

#[derive(Subcommand)]
enum ForestCommand {
    /// Train a forest on the training split of a dataset and write the model file.
    Train(train::TrainArgs),
    /// Relocalize every frame of a split with a trained forest; write pose logs, per-frame errors,
    /// metrics.json and plots.
    Eval(eval::EvalArgs),
}

/// Run `vidloc forest …`.
pub fn run(args: ForestArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ForestCommand::Train(a) => train::run(a),
        ForestCommand::Eval(a) => eval::run(a),
    }
}
