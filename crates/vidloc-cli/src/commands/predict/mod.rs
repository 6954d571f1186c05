//! `vidloc predict`: apply a trained run (or a SCoRe Forest model, `--model`) to frames without
//! poses — a folder of images, a list file, a dataset sequence, a video, or a live stream on
//! standard input — and write a pose per frame. The work is `vidloc_app::predict::run_predict`;
//! this file parses arguments and reports.

mod args;

use std::io::Write;
use std::process::ExitCode;

use vidloc_app::predict::{FrameRecord, Model, PredictRequest, SourceOptions, StreamOptions, run_predict};

use args::Format;
pub use args::PredictArgs;

/// Run `vidloc predict`.
pub fn run(args: PredictArgs) -> anyhow::Result<ExitCode> {
    let model = match (&args.run, &args.model) {
        (Some(dir), _) => Model::Run {
            dir: dir.clone(),
            device: args.device.select()?.device,
        },
        (None, Some(path)) => {
            let lag = (!args.offline).then_some(args.lag);
            let temporal = args.temporal.config(lag)?.map(|c| (c, args.motion_from.clone()));
            Model::Forest {
                path: path.clone(),
                localize: args.localize.config()?,
                temporal,
            }
        }
        (None, None) => anyhow::bail!("--run or --model is required"),
    };
    let request = PredictRequest {
        model,
        input: args.input,
        out: args.out.clone(),
        source: SourceOptions {
            fps: args.fps,
            timestamps: args.timestamps,
            raw: args.raw,
            depth_units_per_metre: args.depth_scale,
            load_color: true,
            load_depth: true,
            lens: None,
        },
        max_pixels: args.max_pixels,
        stream: StreamOptions {
            lag: args.lag,
            window: args.window,
            mc_samples: args.mc_samples,
            seed: args.seed,
        },
        offline: args.offline,
        score: args.score,
    };
    let format = args.format;
    let stdout = std::io::stdout();
    let mut on_record = |r: &FrameRecord| -> std::io::Result<()> {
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
    let prediction = run_predict(request, &mut on_record)?;
    let summary = &prediction.summary;
    eprintln!(
        "{}: {} frames, {} estimated, {:.1} frames/s; compute per frame p50 {:.2} ms, p99 {:.2} ms",
        prediction.source,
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
