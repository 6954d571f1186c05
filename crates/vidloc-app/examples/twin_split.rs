//! The aliased scene's metrics split by twin-room frames: for the `errors.csv` of a `vidloc
//! forest eval` run on a rendered `aliased` scene, the median translation error over all frames
//! (a frame without an estimate counts as infinitely wrong) and the share within 5 cm / 5°, on
//! the twin-room frames (views the other twin shows identically,
//! `vidloc_synth::aliasing::twin_view`), on the others and on all.
//! `cargo run --release --workspace --example twin_split -- DATA EVAL_DIR`.

use std::path::Path;

use vidloc_data::Dataset;
use vidloc_geometry::median;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dataset = Dataset::open(Path::new(&args[1])).expect("dataset");
    let k = dataset.depth_intrinsics.expect("intrinsics");
    let twins = vidloc_app::demo::aliased_twin_frames(&dataset, k.width, k.height).expect("camera");
    let mut reader = csv::Reader::from_path(Path::new(&args[2]).join("errors.csv")).expect("errors.csv");
    // (twin, translation, rotation); no estimate: infinite.
    let rows: Vec<(bool, f64, f64)> = reader
        .records()
        .map(|r| {
            let r = r.expect("errors.csv");
            let key = (r[1].to_string(), r[2].parse::<usize>().expect("frame"));
            let parse = |s: &str| s.parse::<f64>().unwrap_or(f64::INFINITY);
            (twins.contains(&key), parse(&r[4]), parse(&r[5]))
        })
        .collect();
    for (name, keep) in [
        ("twin rooms", Some(true)),
        ("elsewhere", Some(false)),
        ("all", None),
    ] {
        let part: Vec<&(bool, f64, f64)> = rows.iter().filter(|r| keep.is_none_or(|k| r.0 == k)).collect();
        let t: Vec<f64> = part.iter().map(|r| r.1).collect();
        let within = part.iter().filter(|r| r.1 <= 0.05 && r.2 <= 5.0).count();
        println!(
            "{name}: {} frames, median translation {:.3} m, {:.1} % within 5 cm/5°, {} without estimate",
            part.len(),
            median(&t),
            100.0 * within as f64 / part.len().max(1) as f64,
            part.iter().filter(|r| r.1.is_infinite()).count()
        );
    }
}
