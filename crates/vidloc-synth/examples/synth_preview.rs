//! Renders a small dataset of a preset to the given directory (for eyeballing frames):
//! `cargo run --release -p vidloc-synth --example synth_preview -- <preset> <out> [frames]`.

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let preset: vidloc_synth::Preset = args
        .get(1)
        .map(|s| s.parse().expect("preset"))
        .unwrap_or(vidloc_synth::Preset::Room);
    let out = std::path::PathBuf::from(args.get(2).cloned().unwrap_or_else(|| "synth-preview".into()));
    let frames = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(300);
    let opts = vidloc_synth::SynthOptions {
        frames,
        force: true,
        ..Default::default()
    };
    match vidloc_synth::render_scene(preset, &opts, &out, &|| {}) {
        Ok(r) => println!(
            "{} frames, {:.0} frames/s, {} aliased",
            r.frames, r.frames_per_second, r.aliased_frames
        ),
        Err(e) => eprintln!("error: {e}"),
    }
}
