//! Per-frame latency of streaming VidLoc (`vidloc_nn::inference::latency`): one JSON line with
//! p50/p99/mean/max per frame, frames/s sustained and the median of each stage.
//!
//! ```text
//! cargo run --release -p vidloc-nn --example stream_latency -- \
//!     --config crates/vidloc-nn/configs/vidloc-room.toml --set clip.length=100 \
//!     [--frames 300] [--frame-size 64x48] [--lag 0] [--window T]
//! ```
//!
//! `--set key=value` overrides the configuration as in `vidloc train`; `model.weights` and
//! `model.init_backbone_from` are ignored (a fresh network does the same arithmetic).
//! `scripts/predict-latency.sh` runs the README's two configurations.

use std::process::ExitCode;

use burn::prelude::Device;
use vidloc_nn::config::TrainConfig;
use vidloc_nn::inference::StreamOptions;
use vidloc_nn::inference::latency::{LatencyOptions, fresh_model, measure};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn run() -> Result<(), String> {
    let mut config_path = None;
    let mut overrides = Vec::new();
    let mut options = LatencyOptions::default();
    let mut stream = StreamOptions::default();
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || args.next().ok_or_else(|| format!("{flag} needs a value"));
        match flag.as_str() {
            "--config" => config_path = Some(value()?),
            "--set" => overrides.push(value()?),
            "--frames" => options.frames = number(&flag, &value()?)?,
            "--warmup" => options.warmup = Some(number(&flag, &value()?)?),
            "--lag" => stream.lag = number(&flag, &value()?)?,
            "--window" => stream.window = Some(number(&flag, &value()?)?),
            "--frame-size" => {
                let v = value()?;
                let (w, h) = v
                    .split_once('x')
                    .ok_or_else(|| format!("--frame-size {v}: expected WxH"))?;
                options.frame_size = (number(&flag, w)? as u32, number(&flag, h)? as u32);
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let path = config_path.ok_or("--config FILE is required")?;
    let mut config = TrainConfig::load(path.as_ref(), &overrides).map_err(|e| e.to_string())?;
    config.model.weights = None;
    config.model.init_backbone_from = None;
    let device = Device::flex();
    let model = fresh_model(config, &device);
    let (backbone, crop) = (model.config().model.backbone, model.config().data.crop);
    let report = measure(model, stream, &options).map_err(|e| e.to_string())?;
    let mut line = serde_json::to_value(report).map_err(|e| e.to_string())?;
    line["config"] = path.into();
    line["backbone"] = serde_json::to_value(backbone).map_err(|e| e.to_string())?;
    line["crop"] = serde_json::to_value(crop).map_err(|e| e.to_string())?;
    line["frame_size"] = format!("{}x{}", options.frame_size.0, options.frame_size.1).into();
    println!("{line}");
    Ok(())
}

fn number(flag: &str, v: &str) -> Result<usize, String> {
    v.parse()
        .map_err(|_| format!("{flag} {v}: expected a non-negative integer"))
}
