//! Per-frame latency of a streaming [`Relocalizer`]: the numbers of the README's streaming
//! latency table (`scripts/predict-latency.sh` runs the `stream_latency` example of this crate,
//! which calls [`measure`]).
//!
//! A freshly initialised network ([`fresh_model`]) does the same arithmetic as a trained one of
//! the same configuration, so no training run is needed. Frames are seeded random images of
//! [`LatencyOptions::frame_size`] (and depth in metres where the run reads depth), made before
//! the clock starts: the time is what [`Relocalizer::push`] takes, from the decoded frame to the
//! pose (resize/crop, tensor, backbone, head), without image decoding. The first
//! [`LatencyOptions::warmup`] frames are pushed untimed; by default they fill the window, so
//! every timed frame runs the BiLSTM over a full window of `T` frames.

use std::sync::Arc;
use std::time::Instant;

use burn::prelude::*;
use rand::{Rng, SeedableRng};
use serde::Serialize;
use vidloc_data::image::{DepthImage, RgbImage};

use super::{InferenceError, InputFrame, Relocalizer, StreamOptions, TrainedModel};
use crate::config::TrainConfig;
use crate::model::{Network, PoseNormalizer};

/// Distinct frames generated (pushed in turn).
const FRAME_POOL: usize = 8;

/// How [`measure`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatencyOptions {
    /// Timed frames.
    pub frames: usize,
    /// Untimed frames pushed first (`None`: the window length `T · skip`, so every timed frame
    /// sees a full window).
    pub warmup: Option<usize>,
    /// Pixel size of the pushed frames `(width, height)` (they are fitted to the run's stored
    /// size as in prediction).
    pub frame_size: (u32, u32),
    /// Seed of the frames' pixels.
    pub seed: u64,
}

impl Default for LatencyOptions {
    fn default() -> Self {
        LatencyOptions {
            frames: 300,
            warmup: None,
            frame_size: (64, 48),
            seed: 0,
        }
    }
}

/// Per-frame times in milliseconds over the timed frames.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LatencyReport {
    pub frames: usize,
    /// The window `T` in use.
    pub window: usize,
    pub lag: usize,
    pub p50_ms: f64,
    pub p99_ms: f64,
    pub mean_ms: f64,
    pub max_ms: f64,
    /// Frames per second sustained over the timed frames (pushed back to back).
    pub frames_per_s: f64,
    /// CPU time of the process per timed frame (all threads, user + system), milliseconds:
    /// less sensitive than wall time to other processes on a loaded machine. Linux only
    /// (`/proc/self/stat`, 10 ms ticks summed over all frames); `None` elsewhere.
    pub cpu_ms_per_frame: Option<f64>,
    /// Medians of the stages of [`super::StepTiming`].
    pub prepare_p50_ms: f64,
    pub backbone_p50_ms: f64,
    pub head_p50_ms: f64,
}

/// A freshly initialised network of `config` (device seeded with `config.seed`), with unit pose
/// statistics.
pub fn fresh_model(config: TrainConfig, device: &Device) -> Arc<TrainedModel> {
    device.seed(config.seed);
    let network = Network::new(&config.model, config.data.input.channels(), device);
    let stats = vidloc_data::PoseStats {
        mean: [0.0; 3],
        std: [1.0; 3],
    };
    Arc::new(TrainedModel::from_parts(
        network,
        PoseNormalizer { stats },
        config,
        1000.0,
        device,
    ))
}

/// Streams `options.warmup + options.frames` frames through a streaming relocalizer with
/// `stream` and times every push after the warm-up.
pub fn measure(
    model: Arc<TrainedModel>,
    stream: StreamOptions,
    options: &LatencyOptions,
) -> Result<LatencyReport, InferenceError> {
    if options.frames == 0 {
        return Err(InferenceError::Usage("latency: at least one timed frame".into()));
    }
    let input = model.config().data.input;
    let skip = model.config().clip.skip.max(1);
    let mut relocalizer = Relocalizer::streaming(model, stream)?;
    let warmup = options.warmup.unwrap_or(relocalizer.window() * skip);
    let pool = frames(options, input.uses_color(), input.uses_depth());
    let mut times = Vec::with_capacity(options.frames);
    let mut stages = [const { Vec::new() }; 3];
    let started = Instant::now();
    let mut timed_from = started;
    let mut cpu_from = None;
    for i in 0..warmup + options.frames {
        if i == warmup {
            timed_from = Instant::now();
            cpu_from = process_cpu_seconds();
        }
        let mut frame = pool[i % pool.len()].clone();
        frame.timestamp = i as f64 / 30.0;
        let step = Instant::now();
        relocalizer.push(&frame)?;
        let ms = step.elapsed().as_secs_f64() * 1e3;
        if i >= warmup {
            times.push(ms);
            let t = relocalizer.last_step_timing();
            for (all, v) in stages.iter_mut().zip([t.prepare_ms, t.backbone_ms, t.head_ms]) {
                all.push(v);
            }
        }
    }
    let seconds = timed_from.elapsed().as_secs_f64();
    let n = times.len();
    let cpu_ms_per_frame = cpu_from
        .zip(process_cpu_seconds())
        .map(|(from, to)| (to - from) * 1e3 / n as f64);
    let mean = times.iter().sum::<f64>() / n as f64;
    for v in stages.iter_mut().chain(std::iter::once(&mut times)) {
        v.sort_by(f64::total_cmp);
    }
    Ok(LatencyReport {
        frames: n,
        window: relocalizer.window(),
        lag: relocalizer.lag(),
        p50_ms: percentile(&times, 0.5),
        p99_ms: percentile(&times, 0.99),
        mean_ms: mean,
        max_ms: times[n - 1],
        frames_per_s: n as f64 / seconds.max(1e-12),
        cpu_ms_per_frame,
        prepare_p50_ms: percentile(&stages[0], 0.5),
        backbone_p50_ms: percentile(&stages[1], 0.5),
        head_p50_ms: percentile(&stages[2], 0.5),
    })
}

/// User + system CPU seconds of this process so far (Linux: `/proc/self/stat`, assuming the
/// usual 100 ticks per second).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

/// Nearest-rank percentile of sorted, non-empty values.
fn percentile(sorted: &[f64], q: f64) -> f64 {
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// The pool of random frames.
fn frames(options: &LatencyOptions, color: bool, depth: bool) -> Vec<InputFrame> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed);
    let (width, height) = options.frame_size;
    let pixels = (width * height) as usize;
    (0..FRAME_POOL)
        .map(|_| InputFrame {
            rgb: color.then(|| RgbImage {
                width,
                height,
                data: (0..3 * pixels).map(|_| rng.random::<u8>()).collect(),
            }),
            depth: depth.then(|| DepthImage {
                width,
                height,
                data: (0..pixels).map(|_| rng.random_range(0.5f32..4.0)).collect(),
            }),
            timestamp: 0.0,
        })
        .collect()
}
