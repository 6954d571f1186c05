//! How often a frame's distinct RANSAC hypotheses contain the right pose: on a rendered
//! `aliased` scene with a trained model, per part (twin-room frames, others), the share of frames
//! whose winner is within 10 cm of the truth and whose kept hypotheses include one that is, and
//! the mean number kept. What bounds the temporal model: it can only choose a pose RANSAC kept.
//! `cargo run --release --workspace --example hypothesis_recall -- DATA MODEL [K] [PIXELS]`.

use std::path::Path;

use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::{depth_camera, depth_intrinsics, frame_seed, load_rgbd};
use vidloc_forest::{HypothesesConfig, LocalizeConfig, RansacConfig, model_io};
use vidloc_geometry::frame_error;
use vidloc_synth::aliasing::twin_view;
use vidloc_synth::{Camera, Preset, Renderer};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dataset = Dataset::open(Path::new(&args[1])).expect("dataset");
    let forest = model_io::load(Path::new(&args[2])).expect("model");
    let count = args.get(3).map_or(8, |k| k.parse().expect("K"));
    let pixels = args.get(4).map_or(500, |k| k.parse().expect("pixels"));
    let k = depth_intrinsics(&dataset).expect("intrinsics");
    let camera = depth_camera(&k);
    let spec = Preset::Aliased.build();
    let renderer = Renderer::new(
        &spec.scene,
        Camera::seven_scenes(k.width, k.height).expect("camera"),
    );
    let config = LocalizeConfig {
        pixels,
        ransac: RansacConfig {
            min_inliers: 15,
            min_inlier_fraction: 0.03,
            ..RansacConfig::default()
        },
    };
    let keep = HypothesesConfig {
        count,
        ..HypothesesConfig::default()
    };
    // part → (frames, winner right, some kept right, kept)
    let mut parts = [(0usize, 0usize, 0usize, 0usize); 2];
    for (s, seq) in dataset.sequences(Split::Test).enumerate() {
        for f in &seq.frames {
            let image = load_rgbd(f, &k, dataset.depth_units_per_metre()).expect("frame");
            let h =
                forest.localize_hypotheses(&image, &camera, &config, &keep, &[], frame_seed(0, s, f.index));
            let right = |p: &vidloc_forest::RansacPose| frame_error(&p.pose, &f.pose).translation_m < 0.1;
            let twin = twin_view(&renderer, &f.pose);
            if let (Some(tw), true) = (twin, std::env::var("DIAG").is_ok()) {
                let valid = image.valid_pixels();
                let obs = forest.observations(&image, &camera, &valid);
                println!(
                    "{} {}: truth {} twin {} of {}; winner {:?}",
                    seq.name,
                    f.index,
                    obs.count_inliers(&f.pose.0, &config.ransac),
                    obs.count_inliers(&tw.0, &config.ransac),
                    obs.len(),
                    h.best.as_ref().map(|p| (
                        p.inliers,
                        p.observations,
                        frame_error(&p.pose, &f.pose).translation_m
                    ))
                );
            }
            let part = &mut parts[usize::from(twin.is_some())];
            part.0 += 1;
            part.1 += usize::from(h.best.as_ref().is_ok_and(right));
            part.2 += usize::from(h.accepted().any(right));
            part.3 += h.accepted().count();
        }
    }
    for (name, (n, w, any, kept)) in ["elsewhere", "twin rooms"].iter().zip(parts) {
        println!(
            "{name}: {n} frames, winner within 10 cm {:.1} %, a kept hypothesis within 10 cm {:.1} %, {:.2} kept per frame",
            100.0 * w as f64 / n as f64,
            100.0 * any as f64 / n as f64,
            kept as f64 / n as f64
        );
    }
}
