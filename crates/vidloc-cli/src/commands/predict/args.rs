//! `vidloc predict`'s arguments.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use vidloc_app::predict::DecodeLimits;

use super::super::device::DeviceArgs;
use super::super::forest::{LocalizeArgs, TemporalArgs};

/// Apply a trained run to new frames: a TUM pose log, per-frame records with the model's
/// uncertainty, and with `--score` the errors against the sequence's ground truth.
#[derive(Args)]
pub struct PredictArgs {
    /// Run directory written by `vidloc train`.
    #[arg(
        long,
        value_name = "DIR",
        required_unless_present = "model",
        conflicts_with = "model"
    )]
    pub(super) run: Option<PathBuf>,
    /// A SCoRe Forest model file written by `vidloc forest train` instead of a run (RGB-D frames
    /// from the camera it was trained on).
    #[arg(long, value_name = "FILE", alias = "forest")]
    pub(super) model: Option<PathBuf>,
    /// Frames: a folder of images, one image, a list file, a dataset sequence directory, an
    /// H.264 MP4 video, or `-` for PNG/JPEG (or `--raw`) frames on standard input.
    #[arg(long, value_name = "SOURCE")]
    pub(super) input: PathBuf,
    /// Output directory (poses.txt, frames.jsonl; metrics.json and score/ with --score).
    #[arg(short, long, value_name = "DIR", default_value = "out/predict")]
    pub(super) out: PathBuf,
    /// VidLoc (and --model --temporal): emit the pose of frame t−L after frame t (0: causal,
    /// the newest frame's pose).
    #[arg(long, default_value_t = 0)]
    pub(super) lag: usize,
    /// VidLoc: frames the BiLSTM reads (default: the run's clip length).
    #[arg(long, conflicts_with = "model")]
    pub(super) window: Option<usize>,
    /// The offline protocol of `vidloc eval` (covering windows over the whole input, averaged)
    /// instead of streaming; poses come at the end.
    #[arg(long, conflicts_with = "lag")]
    pub(super) offline: bool,
    /// Monte-Carlo dropout passes per frame (Bayesian PoseNet; 0: none).
    #[arg(long, default_value_t = 0, conflicts_with = "model")]
    pub(super) mc_samples: usize,
    /// Seed of the dropout passes (with --model: of the per-frame pixel and RANSAC draws).
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// Frame rate of inputs without timestamps (default 30).
    #[arg(long)]
    pub(super) fps: Option<f64>,
    /// Timestamps (seconds, one per line and frame) for a folder or an unstamped list.
    #[arg(long, value_name = "FILE")]
    pub(super) timestamps: Option<PathBuf>,
    /// Standard input carries raw RGB frames of WxH pixels (e.g. 640x480) instead of PNG/JPEG.
    #[arg(long, value_parser = parse_size, value_name = "WxH")]
    pub(super) raw: Option<(u32, u32)>,
    /// Largest image decoded, width × height pixels: larger ones are refused from their header
    /// (a decompression bomb never allocates its pixels).
    #[arg(long, default_value_t = DecodeLimits::DEFAULT_MAX_PIXELS, value_parser = clap::value_parser!(u64).range(1..))]
    pub(super) max_pixels: u64,
    /// Depth PNG units per metre for folders and lists (1000: millimetres; TUM: 5000).
    #[arg(long, default_value_t = 1000.0)]
    pub(super) depth_scale: f64,
    /// Compare with the ground truth of a dataset sequence (same metrics as `vidloc eval`).
    #[arg(long)]
    pub(super) score: bool,
    /// Also write every record to standard output, one line each, flushed per frame.
    #[arg(long, value_enum)]
    pub(super) format: Option<Format>,
    #[command(flatten)]
    pub(super) device: DeviceArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest (--model)")]
    pub(super) localize: LocalizeArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest + temporal (--model --temporal)")]
    pub(super) temporal: TemporalArgs,
    /// A dataset whose training walks give the temporal model's motion prior (default: the prior
    /// the model recorded from its training walks; needed for models trained before it did).
    #[arg(long, value_name = "DIR", requires = "temporal")]
    pub(super) motion_from: Option<PathBuf>,
}

/// Records on standard output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(super) enum Format {
    /// One JSON object per frame (the lines of frames.jsonl).
    Jsonl,
    /// One TUM pose line per estimated frame (the lines of poses.txt).
    Tum,
}

fn parse_size(s: &str) -> anyhow::Result<(u32, u32)> {
    let bad = || anyhow::anyhow!("{s:?}: expected WxH, e.g. 640x480");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?))
}
