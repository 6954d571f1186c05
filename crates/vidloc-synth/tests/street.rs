//! The synthetic street round trip: what `render_street` writes in the RobotCar layout, the
//! RobotCar reader reads back with the poses the images were rendered from.

use vidloc_data::robotcar::{PoseSource, RobotCarOptions};
use vidloc_data::{Dataset, Layout, OpenOptions, Split};
use vidloc_geometry::{CamToWorld, Pose, Quat, frame_error};
use vidloc_synth::street::{UTM_ORIGIN, mosaic, plan_traversals, vehicle_ned};
use vidloc_synth::{SynthOptions, render_street};

fn small() -> SynthOptions {
    SynthOptions {
        seed: 3,
        sequences: 3,
        frames: 12,
        width: 32,
        height: 24,
        frame_rate_hz: 4.0,
        ..SynthOptions::default()
    }
}

#[test]
fn reader_recovers_the_rendered_poses() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("street");
    let opts = small();
    let report = render_street(&opts, &out, &|| {}).unwrap();
    assert_eq!(report.frames, 36);
    let plans = plan_traversals(&opts);
    let ins = Dataset::open(&out).unwrap();
    let vo_opts = OpenOptions {
        robotcar: RobotCarOptions {
            poses: PoseSource::Vo,
            ..RobotCarOptions::default()
        },
        ..OpenOptions::default()
    };
    let vo = Dataset::open_with(&out, &vo_opts).unwrap();
    assert_eq!(ins.layout, Layout::RobotCar);
    // The rendering camera, from scene.json.
    let k = ins.color_intrinsics.expect("scene.json intrinsics");
    assert_eq!((k.width, k.height, k.fx), (32, 24, 585.0 * 32.0 / 640.0));
    let splits: Vec<Split> = ins.sequences.iter().map(|s| s.split).collect();
    assert_eq!(splits, [Split::Train, Split::Train, Split::Test]);
    // The reader's origin: the first INS line of the first training traversal, 0.2 s before its
    // first image.
    let first = &plans[0];
    let origin = vehicle_ned(&first.camera_at(first.stamps_us()[0] - 200_000)).translation;
    // Reader camera = F · rendered camera (A and A⁻¹ cancel), moved to the origin.
    let flip = Quat::from_wxyz(0.0, 1.0, 0.0, 0.0).unwrap();
    let mut worst = (0.0f64, 0.0f64);
    for ds in [&ins, &vo] {
        for (seq, plan) in ds.sequences.iter().zip(&plans) {
            assert_eq!(seq.name, plan.name);
            assert_eq!(seq.frames.len(), 12);
            for (f, &t) in seq.frames.iter().zip(plan.stamps_us()) {
                let ned = vehicle_ned(&plan.camera_at(t));
                let expected = CamToWorld(Pose::new(
                    flip * plan.camera_at(t).orientation(),
                    std::array::from_fn(|k| ned.translation[k] - origin[k]),
                ));
                let e = frame_error(&f.pose, &expected);
                worst = (worst.0.max(e.translation_m), worst.1.max(e.rotation_deg));
                assert!((f.timestamp - t as f64 * 1e-6).abs() < 1e-6);
            }
        }
    }
    // INS lines every 20 ms, interpolated; positions written to the micrometre.
    assert!(worst.0 < 0.005 && worst.1 < 0.05, "worst error {worst:?}");
    // The world is north-east-down around the UTM-like origin: the camera stays at road height.
    assert!(ins.frames(Split::Test).all(|f| f.pose.position()[2].abs() < 1e-6));
    assert!(origin[0] > UTM_ORIGIN[0] && origin[0] < UTM_ORIGIN[0] + 120.0);
}

#[test]
fn traversals_drive_at_5_to_15_mps_in_different_light_and_the_same_seed_gives_the_same_bytes() {
    let opts = SynthOptions {
        sequences: 5,
        frames: 300,
        frame_rate_hz: 10.0,
        ..small()
    };
    let plans = plan_traversals(&opts);
    for p in &plans {
        assert!(p.min_speed_mps >= 5.0 && p.max_speed_mps <= 15.0, "{p:?}");
        assert!(p.max_speed_mps > p.min_speed_mps + 2.0, "slows for corners");
        // About 30 s of driving at 5–15 m/s.
        assert!((150.0..450.0).contains(&p.distance_m), "{}", p.distance_m);
    }
    let weathers: std::collections::BTreeSet<String> =
        plans.iter().map(|p| format!("{:?}", p.weather)).collect();
    assert_eq!(weathers.len(), 5);
    assert!(plans.iter().any(|p| p.appearance.fog_density > 0.0));

    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let mut opts = small();
    opts.sequences = 2;
    opts.frames = 3;
    render_street(&opts, &a, &|| {}).unwrap();
    render_street(&opts, &b, &|| {}).unwrap();
    let ds = Dataset::open(&a).unwrap();
    for f in ds.frames(Split::Train).chain(ds.frames(Split::Test)) {
        let rel = f.color.strip_prefix(&a).unwrap();
        assert_eq!(
            std::fs::read(&f.color).unwrap(),
            std::fs::read(b.join(rel)).unwrap()
        );
    }
    for file in ["scene.json", "TrainSplit.txt", "TestSplit.txt"] {
        assert_eq!(
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap()
        );
    }
}

#[test]
fn odd_sizes_are_refused_and_the_mosaic_samples_the_filter_colour() {
    let tmp = tempfile::tempdir().unwrap();
    let mut opts = small();
    opts.width = 33;
    let e = render_street(&opts, &tmp.path().join("x"), &|| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("must be even"), "{e}");
    assert!(!tmp.path().join("x").exists());
    // GBRG: G at (0,0), B at (0,1), R at (1,0).
    let rgb: Vec<u8> = (0..4).flat_map(|i| [10 + i, 20 + i, 30 + i]).collect();
    let raw = mosaic(&rgb, 2, 2, vidloc_data::image::bayer::BayerPattern::Gbrg);
    assert_eq!(raw, [20, 31, 12, 23]);
}
