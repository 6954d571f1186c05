//! Render throughput of whole datasets at the default 160×120 (the target is ≥ 200 frames/s on
//! two cores, trajectory planning, PNG encoding and file writes included). Run with
//! `cargo bench -p vidloc-synth --bench render_speed`; prints one JSON line per preset.
//!
//! Besides wall-clock rates it reports frames per CPU-second of this process (user + system time
//! from `/proc/self/stat`), which stays meaningful on a machine shared with other jobs: on `n`
//! uncontended cores the wall-clock rate approaches `n ×` that figure.

use std::time::Instant;

use vidloc_synth::{Preset, SynthOptions, render_scene};

/// User + system CPU seconds of this process so far (Linux), if readable.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

fn main() {
    let frames: usize = std::env::var("SYNTH_BENCH_FRAMES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    for preset in Preset::ALL {
        let dir = tempfile::tempdir().expect("temp dir");
        let out = dir.path().join(preset.name());
        let opts = SynthOptions {
            seed: 1,
            sequences: 4,
            frames,
            ..SynthOptions::default()
        };
        let (t, cpu0) = (Instant::now(), cpu_seconds());
        let report = render_scene(preset, &opts, &out, &|| {}).expect("render");
        let (total, cpu1) = (t.elapsed().as_secs_f64(), cpu_seconds());
        let per_cpu_s = match (cpu0, cpu1) {
            (Some(a), Some(b)) if b > a => format!("{:.1}", report.frames as f64 / (b - a)),
            _ => "null".into(),
        };
        println!(
            "{{\"preset\":\"{preset}\",\"frames\":{},\"threads\":{},\"render_fps\":{:.1},\"end_to_end_fps\":{:.1},\"frames_per_cpu_second\":{per_cpu_s}}}",
            report.frames,
            rayon::current_num_threads(),
            report.frames_per_second,
            report.frames as f64 / total,
        );
    }
}
