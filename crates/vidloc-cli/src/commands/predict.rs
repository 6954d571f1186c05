//! `vidloc predict`: apply a trained run (or a SCoRe Forest model, `--forest`) to frames without
//! poses — a folder of images, a list file, a dataset sequence, a video, or a live stream on
//! standard input — and write a pose per frame. The work is `vidloc_predict::predict` /
//! `predict_forest`; this file parses arguments and reports.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, ValueEnum};
use vidloc_data::frames::{self, SourceOptions};
use vidloc_data::image::DecodeLimits;
use vidloc_nn::predict::{StreamOptions, TrainedModel};
use vidloc_predict::{ForestPredictOptions, FrameRecord, PredictOptions, predict, predict_forest};

use super::device::DeviceArgs;
use super::forest::{LocalizeArgs, TemporalArgs};

/// Apply a trained run to new frames: a TUM pose log, per-frame records with the model's
/// uncertainty, and with `--score` the errors against the sequence's ground truth.
#[derive(Args)]
pub struct PredictArgs {
    /// Run directory written by `vidloc train`.
    #[arg(long, required_unless_present = "forest", conflicts_with = "forest")]
    run: Option<PathBuf>,
    /// A SCoRe Forest model written by `vidloc forest train` instead of a run (RGB-D frames from
    /// the camera it was trained on).
    #[arg(long, value_name = "MODEL")]
    forest: Option<PathBuf>,
    /// Frames: a folder of images, one image, a list file, a dataset sequence directory, an
    /// H.264 MP4 video, or `-` for PNG/JPEG (or `--raw`) frames on standard input.
    #[arg(long)]
    input: PathBuf,
    /// Output directory (poses.txt, frames.jsonl; metrics.json and score/ with --score).
    #[arg(long, default_value = "out/predict")]
    out: PathBuf,
    /// VidLoc (and --forest --temporal): emit the pose of frame t−L after frame t (0: causal,
    /// the newest frame's pose).
    #[arg(long, default_value_t = 0)]
    lag: usize,
    /// VidLoc: frames the BiLSTM reads (default: the run's clip length).
    #[arg(long, conflicts_with = "forest")]
    window: Option<usize>,
    /// The offline protocol of `vidloc eval` (covering windows over the whole input, averaged)
    /// instead of streaming; poses come at the end.
    #[arg(long, conflicts_with = "lag")]
    offline: bool,
    /// Monte-Carlo dropout passes per frame (Bayesian PoseNet; 0: none).
    #[arg(long, default_value_t = 0, conflicts_with = "forest")]
    mc_samples: usize,
    /// Seed of the dropout passes (with --forest: of the per-frame pixel and RANSAC draws).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Frame rate of inputs without timestamps (default 30).
    #[arg(long)]
    fps: Option<f64>,
    /// Timestamps (seconds, one per line and frame) for a folder or an unstamped list.
    #[arg(long)]
    timestamps: Option<PathBuf>,
    /// Standard input carries raw RGB frames of WxH pixels (e.g. 640x480) instead of PNG/JPEG.
    #[arg(long, value_parser = parse_size, value_name = "WxH")]
    raw: Option<(u32, u32)>,
    /// Largest image decoded, width × height pixels: larger ones are refused from their header
    /// (a decompression bomb never allocates its pixels).
    #[arg(long, default_value_t = DecodeLimits::DEFAULT_MAX_PIXELS, value_parser = clap::value_parser!(u64).range(1..))]
    max_pixels: u64,
    /// Depth PNG units per metre for folders and lists (1000: millimetres; TUM: 5000).
    #[arg(long, default_value_t = 1000.0)]
    depth_scale: f64,
    /// Compare with the ground truth of a dataset sequence (same metrics as `vidloc eval`).
    #[arg(long)]
    score: bool,
    /// Also write every record to standard output, one line each, flushed per frame.
    #[arg(long, value_enum)]
    format: Option<Format>,
    #[command(flatten)]
    device: DeviceArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest (--forest)")]
    localize: LocalizeArgs,
    #[command(flatten, next_help_heading = "SCoRe Forest + temporal (--forest --temporal)")]
    temporal: TemporalArgs,
    /// A dataset whose training walks give the temporal model's motion prior (required with
    /// --temporal).
    #[arg(long, value_name = "DATA", requires = "temporal")]
    motion_from: Option<PathBuf>,
}

/// Records on standard output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Format {
    /// One JSON object per frame (the lines of frames.jsonl).
    Jsonl,
    /// One TUM pose line per estimated frame (the lines of poses.txt).
    Tum,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s:?}: expected WxH, e.g. 640x480"))?;
    let parse = |v: &str| {
        v.parse::<u32>()
            .map_err(|_| format!("{s:?}: expected WxH, e.g. 640x480"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Run `vidloc predict`.
pub fn run(args: PredictArgs) -> anyhow::Result<ExitCode> {
    DecodeLimits {
        max_pixels: args.max_pixels,
    }
    .set_for_process();
    if let Some((w, h)) = args.raw
        && u64::from(w) * u64::from(h) > args.max_pixels
    {
        anyhow::bail!(
            "--raw {w}x{h}: frames of {} pixels are over --max-pixels {}",
            u64::from(w) * u64::from(h),
            args.max_pixels
        );
    }
    // What the source must decode: a forest reads RGB-D, a network its run's input mode.
    let (model, forest) = match (&args.run, &args.forest) {
        (Some(run), _) => {
            let device = args.device.select()?.device;
            let model = TrainedModel::load(run, &device)
                .with_context(|| format!("loading trained run {}", run.display()))?;
            (Some(model), None)
        }
        (None, Some(path)) => {
            let forest = vidloc_forest::model_io::load(path)
                .with_context(|| format!("loading forest model {}", path.display()))?;
            (None, Some(forest))
        }
        (None, None) => anyhow::bail!("--run or --forest is required"),
    };
    let (load_color, load_depth) = match &model {
        Some(m) => (
            m.config().data.input.uses_color(),
            m.config().data.input.uses_depth(),
        ),
        None => (true, true),
    };
    let source = frames::open(
        &args.input,
        &SourceOptions {
            fps: args.fps,
            timestamps: args.timestamps.clone(),
            raw: args.raw,
            depth_units_per_metre: args.depth_scale,
            load_color,
            load_depth,
            lens: model.as_ref().and_then(|m| m.lens().copied()),
        },
    )?;
    let description = source.description.clone();
    // The one progress policy (vidloc_data::progress); frames/s in the message. A stream's
    // length grows with it.
    let stream = source.len().is_none();
    let bar = vidloc_data::progress::bar(source.len().unwrap_or(0) as u64, "predicting");
    let started = Instant::now();
    let stdout = std::io::stdout();
    let format = args.format;
    let mut on_record = |r: &FrameRecord| -> std::io::Result<()> {
        if stream {
            bar.inc_length(1);
        }
        bar.inc(1);
        if bar.position().is_multiple_of(10) {
            let rate = bar.position() as f64 / started.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!("predicting, {rate:.1} frames/s"));
        }
        let line = match format {
            None => return Ok(()),
            Some(Format::Jsonl) => Some(r.to_json_line()),
            Some(Format::Tum) => r.tum_line(),
        };
        if let Some(line) = line {
            let mut out = stdout.lock();
            writeln!(out, "{line}")?;
            out.flush()?;
        }
        Ok(())
    };
    let summary = match (model, forest) {
        (Some(model), _) => {
            let options = PredictOptions {
                stream: StreamOptions {
                    lag: args.lag,
                    window: args.window,
                    mc_samples: args.mc_samples,
                    seed: args.seed,
                },
                offline: args.offline,
                score: args.score,
            };
            predict(Arc::new(model), source, &args.out, &options, &mut on_record)?
        }
        (None, Some(forest)) => {
            let lag = (!args.offline).then_some(args.lag);
            let temporal = match args.temporal.config(lag)? {
                None if args.lag != 0 || args.offline => {
                    anyhow::bail!("--lag and --offline apply to a forest only with --temporal")
                }
                None => None,
                Some(config) => {
                    let data = args
                        .motion_from
                        .as_deref()
                        .context("--temporal needs --motion-from DATA (the training walks' motion prior)")?;
                    let dataset = vidloc_data::Dataset::open(data)
                        .with_context(|| format!("opening {} for the motion prior", data.display()))?;
                    let prior = vidloc_forest::dataset::temporal::training_motion_prior(&dataset)?;
                    Some((config, prior))
                }
            };
            let options = ForestPredictOptions {
                localize: args.localize.config()?,
                seed: args.seed,
                score: args.score,
                temporal,
            };
            predict_forest(&forest, source, &args.out, &options, &mut on_record)?
        }
        (None, None) => unreachable!("checked above"),
    };
    bar.finish_and_clear();
    eprintln!(
        "{description}: {} frames, {} estimated, {:.1} frames/s; compute per frame p50 {:.2} ms, p99 {:.2} ms",
        summary.frames,
        summary.estimated,
        summary.frames as f64 / summary.seconds.max(1e-9),
        summary.compute_ms_p50,
        summary.compute_ms_p99
    );
    if let Some((name, m)) = &summary.score {
        let fmt = |v: Option<f64>, unit: &str| v.map_or("n/a".into(), |v| format!("{v:.3} {unit}"));
        eprintln!(
            "{name}: median error {}, {}; {:.1} % within 5 cm/5° ({} frames, {} without estimate)",
            fmt(m.median_translation_m, "m"),
            fmt(m.median_rotation_deg, "°"),
            m.pct_5cm_5deg,
            m.frames,
            m.frames_without_estimate
        );
    }
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}
