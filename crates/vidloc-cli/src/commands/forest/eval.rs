//! `vidloc forest eval`: relocalize a split with a trained forest (per frame, or with the
//! temporal model over each frame's hypotheses) and write the shared evaluation outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::forest::{Split, evaluate_forest};

use super::localize::{LocalizeArgs, TemporalArgs};

#[derive(Args)]
pub(super) struct EvalArgs {
    /// Model file written by `vidloc forest train`.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// Dataset root (as for `train`).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Output directory (created): poses/, errors.csv, forest_frames.csv, metrics.json, plots/
    /// (and forest_hypotheses.csv with --temporal).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Split to relocalize.
    #[arg(long, default_value_t = Split::Test)]
    split: Split,
    #[command(flatten)]
    localize: LocalizeArgs,
    #[command(flatten)]
    temporal: TemporalArgs,
    /// With --temporal, stream: decide each frame once this many later frames are in (0: the
    /// forward filter only); without it, offline (Viterbi over the whole sequence).
    #[arg(long, requires = "temporal")]
    lag: Option<usize>,
    /// Seed of the per-frame pixel and RANSAC draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub(super) fn run(a: EvalArgs) -> anyhow::Result<ExitCode> {
    let config = a.localize.config()?;
    let temporal = a.temporal.config(a.lag)?;
    let evaluation = evaluate_forest(
        &a.model,
        &a.data,
        a.split,
        &config,
        temporal.as_ref(),
        a.seed,
        &a.out,
    )?;
    out!("{}", evaluation.render());
    Ok(ExitCode::SUCCESS)
}
