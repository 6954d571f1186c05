//! Why does a frame get no estimate? For every test frame of a dataset: how many sampled pixels
//! the ground-truth pose explains (the forest's share of right predictions), what RANSAC found,
//! and its error. `cargo run --release -p vidloc-forest --example coverage -- DATA MODEL [PIXELS [SPLIT [STRIDE [MIN_FRACTION [THRESHOLD_PX [MIN_INLIERS]]]]]]`
//! (MODEL from `vidloc forest train`).

use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::{depth_camera, depth_intrinsics, load_rgbd};
use vidloc_forest::{LocalizeConfig, RansacConfig, model_io};
use vidloc_geometry::frame_error;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dataset = Dataset::open(std::path::Path::new(&args[1])).expect("dataset");
    let forest = model_io::load(std::path::Path::new(&args[2])).expect("model");
    let mut config = LocalizeConfig::default();
    if let Some(p) = args.get(3) {
        config.pixels = p.parse().expect("pixels");
    }
    let split: Split = args.get(4).map_or(Split::Test, |s| s.parse().expect("split"));
    let stride: usize = args.get(5).map_or(1, |s| s.parse().expect("stride"));
    if let Some(f) = args.get(6) {
        config.ransac.min_inlier_fraction = f.parse().expect("min inlier fraction");
    }
    if let Some(px) = args.get(7) {
        config.ransac.inlier_threshold_px = px.parse().expect("inlier threshold px");
    }
    if let Some(n) = args.get(8) {
        config.ransac.min_inliers = n.parse().expect("min inliers");
    }
    let k = depth_intrinsics(&dataset).unwrap();
    let camera = depth_camera(&k);
    let units = dataset.depth_units_per_metre();
    println!("frame valid obs gt_in10 gt_in3 gt_frac10 result inliers t_cm r_deg");
    for (i, frame) in dataset.frames(split).enumerate().step_by(stride) {
        let image = load_rgbd(frame, &k, units).unwrap();
        let valid = image.valid_pixels();
        let obs = forest.observations(&image, &camera, &valid);
        let at = |m: f64| {
            let c = RansacConfig {
                inlier_threshold_m: m,
                ..config.ransac.clone()
            };
            obs.count_inliers(&frame.pose.0, &c)
        };
        let (gt10, gt3) = (at(0.1), at(0.03));
        let r = forest.localize(&image, &camera, &config, i as u64);
        let (res, inl, t, rd) = match &r {
            Ok(p) => {
                let e = frame_error(&p.pose, &frame.pose);
                (
                    "ok".to_string(),
                    p.inliers,
                    e.translation_m * 100.0,
                    e.rotation_deg,
                )
            }
            Err(e) => (format!("{e:?}").replace(' ', ""), 0, f64::NAN, f64::NAN),
        };
        println!(
            "{i} {} {} {gt10} {gt3} {:.3} {res} {inl} {t:.2} {rd:.2}",
            valid.len(),
            obs.len(),
            gt10 as f64 / obs.len().max(1) as f64
        );
    }
}
