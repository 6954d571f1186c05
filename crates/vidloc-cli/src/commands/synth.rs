//! `vidloc synth`: render a synthetic scene in the Microsoft 7-Scenes layout (indoor presets) or
//! the Oxford RobotCar layout (`street`), for training and evaluating where real datasets are not
//! available (see the `vidloc-synth` crate).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::synth::{SceneChoice, SynthOptions, render};

/// Render a synthetic scene: indoor rooms (colour, depth, poses, splits, scene.json) in the
/// 7-Scenes layout, or an outdoor driving route in the RobotCar layout.
#[derive(Args)]
pub struct SynthArgs {
    /// Scene: `room` (one distinctive room), `aliased` (two identical rooms 8.5 m apart between
    /// distinctive ones: single frames are ambiguous there, short clips are not), or `street` (a
    /// car driving laps of a city block at 5–15 m/s, each traversal in other lighting or
    /// weather, written in the Oxford RobotCar layout: Bayer PNGs, stereo.timestamps,
    /// gps/ins.csv, vo/vo.csv; --sequences are traversals, the car covers about 10 m/s ÷ --fps
    /// per frame and a lap is about 300 m).
    #[arg(long, default_value = "room")]
    scene: SceneChoice,
    /// Output dataset directory. It must not exist or be empty, unless --force; it appears only
    /// once complete (frames are rendered into a sibling `<out>.tmp-XXXXXX` first).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Seed of the trajectories, the per-sequence lighting and the sensor noise (the same seed
    /// gives the same bytes).
    #[arg(long, default_value_t = SynthOptions::default().seed)]
    seed: u64,
    /// Number of sequences; the last third (at least one) form the test split.
    #[arg(long, default_value_t = SynthOptions::default().sequences)]
    sequences: usize,
    /// Frames per sequence (30 frames per second of walking).
    #[arg(long, default_value_t = SynthOptions::default().frames)]
    frames: usize,
    /// Image width in pixels (intrinsics: 7-Scenes' 585 px focal length scaled by width/640).
    #[arg(long, default_value_t = SynthOptions::default().width)]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = SynthOptions::default().height)]
    height: u32,
    /// Frames per second (the walk is at about 0.3 m/s, so a lower rate covers more of the
    /// scene per frame); recorded in scene.json, whose readers take timestamps from it.
    #[arg(long, default_value_t = SynthOptions::default().frame_rate_hz)]
    fps: f64,
    /// Render clean images, without the per-frame sensor noise.
    #[arg(long)]
    no_noise: bool,
    /// Replace an existing non-empty output directory (only a previous synthetic scene, i.e. one
    /// holding a scene.json, is ever deleted).
    #[arg(long)]
    force: bool,
}

pub fn run(args: SynthArgs) -> anyhow::Result<ExitCode> {
    let opts = SynthOptions {
        seed: args.seed,
        sequences: args.sequences,
        frames: args.frames,
        width: args.width,
        height: args.height,
        frame_rate_hz: args.fps,
        sensor_noise: !args.no_noise,
        force: args.force,
    };
    let report = render(args.scene, &opts, &args.out)?;
    let list = |v: &[u32]| v.iter().map(u32::to_string).collect::<Vec<_>>().join(",");
    outln!(
        "rendered {} frames of '{}' ({} sequences: train {}, test {}; {} aliased frames) to {} in {:.1} s: {:.0} frames/s",
        report.frames,
        args.scene,
        report.train_sequences.len() + report.test_sequences.len(),
        list(&report.train_sequences),
        list(&report.test_sequences),
        report.aliased_frames,
        report.out.display(),
        report.render_seconds,
        report.frames_per_second
    );
    Ok(ExitCode::SUCCESS)
}
