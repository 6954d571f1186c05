//! Which refused frames of the aliased scene are twin-room frames? Reads the `forest_frames.csv`
//! that `vidloc forest eval` wrote for a rendered `aliased` scene and counts, inside and outside
//! the twin rooms (views the other twin shows identically, `vidloc_synth::aliasing::twin_view`),
//! the frames without an estimate and why, and the answered frames' median translation error
//! (from the same run's `errors.csv`).
//! `cargo run --release -p vidloc-app --example twin_refusals -- DATA EVAL_DIR [LIST]` (LIST: also
//! print every refused non-twin frame).

use std::collections::BTreeMap;
use std::path::Path;

use vidloc_data::Dataset;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dataset = Dataset::open(Path::new(&args[1])).expect("dataset");
    let dir = Path::new(&args[2]);
    let list = args.get(3).is_some();
    let k = dataset.depth_intrinsics.expect("intrinsics");
    let twins = vidloc_app::demo::aliased_twin_frames(&dataset, k.width, k.height).expect("camera");
    let read = |name: &str| -> Vec<csv::StringRecord> {
        let mut r = csv::Reader::from_path(dir.join(name)).expect(name);
        r.records().map(|x| x.expect(name)).collect()
    };
    // Part (twin or not) → (frames, refused, reason → count).
    let mut parts: BTreeMap<bool, (usize, usize, BTreeMap<String, usize>)> = BTreeMap::new();
    for c in read("forest_frames.csv") {
        let key = (c[0].to_string(), c[1].parse::<usize>().expect("frame"));
        let twin = twins.contains(&key);
        let e = parts.entry(twin).or_default();
        e.0 += 1;
        if &c[2] == "false" {
            e.1 += 1;
            // "best pose has N inliers, …": N bucketed by tens.
            let words: Vec<&str> = c[5].split(' ').collect();
            let reason = match words.get(3).and_then(|w| w.parse::<usize>().ok()) {
                Some(n) if c[5].starts_with("best pose has") => {
                    format!("best pose has {}0-{}9 inliers", n / 10, n / 10)
                }
                _ => c[5].to_string(),
            };
            *e.2.entry(reason).or_default() += 1;
            if list && !twin {
                println!("refused outside the twins: {} {} ({})", key.0, key.1, &c[5]);
            }
        }
    }
    // errors.csv: method, sequence, frame, timestamp, translation_m, …
    let mut errs: BTreeMap<bool, Vec<f64>> = BTreeMap::new();
    for c in read("errors.csv") {
        if let Ok(t) = c[4].parse::<f64>() {
            let key = (c[1].to_string(), c[2].parse::<usize>().expect("frame"));
            errs.entry(twins.contains(&key)).or_default().push(t);
        }
    }
    for (twin, (n, refused, reasons)) in &parts {
        let mut e = errs.get(twin).cloned().unwrap_or_default();
        e.sort_by(f64::total_cmp);
        let within = |m: f64| e.iter().filter(|&&x| x <= m).count();
        println!(
            "{}: {n} frames, {refused} without estimate; answered median {:.3} m, {} within 5 cm, {} within 1 m",
            if *twin { "twin rooms" } else { "elsewhere" },
            e.get(e.len() / 2).copied().unwrap_or(f64::NAN),
            within(0.05),
            within(1.0),
        );
        for (r, k) in reasons {
            println!("  {k:5}  {r}");
        }
    }
}
