//! TUM RGB-D: timestamp association, pose interpolation, splits of a multi-sequence root.

mod common;

use std::path::Path;

use vidloc_data::image::load_depth_scaled;
use vidloc_data::sevenscenes::write_color_png;
use vidloc_data::{Dataset, Intrinsics, Layout, Split};

fn depth_png(path: &Path, value: u16) {
    ::image::ImageBuffer::<::image::Luma<u16>, Vec<u16>>::from_pixel(
        common::W,
        common::H,
        ::image::Luma([value]),
    )
    .save(path)
    .unwrap();
}

/// A sequence with colour at 1.00, 1.02, 1.10 s, depth at 1.005, 1.021, 1.15 s, and ground truth
/// at 0.99, 1.01, 1.03 s moving 2 m along x and turning 0.1 rad about z per sample.
fn sequence(dir: &Path) {
    std::fs::create_dir_all(dir.join("rgb")).unwrap();
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    let mut rgb = "# color images\n# timestamp filename\n".to_string();
    for (i, t) in ["1.000000", "1.020000", "1.100000"].iter().enumerate() {
        write_color_png(
            &dir.join(format!("rgb/{t}.png")),
            common::W,
            common::H,
            &common::color(i),
        )
        .unwrap();
        rgb.push_str(&format!("{t} rgb/{t}.png\n"));
    }
    let mut depth = "# depth maps\n".to_string();
    for t in ["1.005000", "1.021000", "1.150000"] {
        depth_png(&dir.join(format!("depth/{t}.png")), 5000);
        depth.push_str(&format!("{t} depth/{t}.png\n"));
    }
    std::fs::write(dir.join("rgb.txt"), rgb).unwrap();
    std::fs::write(dir.join("depth.txt"), depth).unwrap();
    let mut gt = "# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n".to_string();
    for (k, t) in [0.99, 1.01, 1.03].iter().enumerate() {
        let half = 0.05 * k as f64; // rotation angle 0.1·k about z
        gt.push_str(&format!(
            "{t} {} 0 1.5 0 0 {} {}\n",
            2.0 * k as f64,
            half.sin(),
            half.cos()
        ));
    }
    std::fs::write(dir.join("groundtruth.txt"), gt).unwrap();
}

#[test]
fn frames_are_associated_and_poses_interpolated() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("rgbd_dataset_freiburg1_test");
    sequence(&dir);
    let scan = Dataset::scan(&dir, &Default::default()).unwrap();
    assert!(scan.problems.is_empty(), "{:?}", scan.problems);
    // 1.10 s has no depth within 0.02 s (nearest 1.15 s) and no ground truth after it: left out.
    assert_eq!(scan.notes.len(), 1);
    assert!(
        scan.notes[0]
            .to_string()
            .starts_with(&format!("{}:5: no depth frame", dir.join("rgb.txt").display()))
    );
    let ds = scan.dataset;
    assert_eq!(ds.layout, Layout::Tum);
    assert_eq!(ds.sequences.len(), 1);
    let seq = &ds.sequences[0];
    assert_eq!(
        (seq.name.as_str(), seq.split),
        ("rgbd_dataset_freiburg1_test", Split::Test)
    );
    assert_eq!(seq.frames.len(), 2);
    // 1.00 s is halfway between 0.99 s and 1.01 s: x = 1, angle 0.05 rad; 1.02 s: x = 3, 0.15 rad.
    for (f, (x, angle, depth)) in seq
        .frames
        .iter()
        .zip([(1.0, 0.05, "1.005000"), (3.0, 0.15, "1.021000")])
    {
        let p = f.pose.position();
        assert!(
            (p[0] - x).abs() < 1e-9 && p[1].abs() < 1e-12 && (p[2] - 1.5).abs() < 1e-12,
            "{p:?}"
        );
        assert!((f.pose.orientation().angle_rad() - angle).abs() < 1e-9);
        assert_eq!(f.depth.as_ref().unwrap(), &dir.join(format!("depth/{depth}.png")));
    }
    assert_eq!(seq.frames[1].index, 1);
    assert!((seq.frames[1].timestamp - 1.02).abs() < 1e-12);
    // TUM depth is 5000 units per metre: a sample of 5000 is 1 m.
    assert_eq!(ds.depth_units_per_metre(), 5000.0);
    let d = load_depth_scaled(seq.frames[0].depth.as_ref().unwrap(), ds.depth_units_per_metre()).unwrap();
    assert!(d.data.iter().all(|&v| v == 1.0));
    // A freiburg1 sequence: the documented freiburg1 colour camera, for colour and (registered
    // 1:1) depth, at the images' size.
    let fr1 = vidloc_data::tum::FREIBURG1_COLOR.scaled_to(common::W, common::H);
    assert_eq!(ds.color_intrinsics, Some(fr1));
    assert_eq!(ds.depth_intrinsics, Some(fr1));
}

#[test]
fn intrinsics_come_from_camera_txt_then_the_name_then_the_ros_default() {
    use vidloc_data::tum::{FREIBURG1_COLOR, FREIBURG2_COLOR, FREIBURG3_COLOR, camera_for_name};
    assert_eq!(
        camera_for_name("rgbd_dataset_freiburg2_desk").unwrap().0,
        FREIBURG2_COLOR
    );
    assert_eq!(camera_for_name("fr3_office-c004").unwrap().0, FREIBURG3_COLOR);
    assert_eq!(camera_for_name("FR1-rpy").unwrap().0, FREIBURG1_COLOR);
    assert!(camera_for_name("frames").is_none() && camera_for_name("fr12").is_none());
    assert_eq!(FREIBURG1_COLOR.fx, 517.3);
    assert_eq!((FREIBURG2_COLOR.cx, FREIBURG3_COLOR.fy), (325.1, 539.2));

    let tmp = tempfile::tempdir().unwrap();
    // No camera in the name: the ROS default.
    let plain = tmp.path().join("plain");
    sequence(&plain);
    let ds = Dataset::open(&plain).unwrap();
    assert_eq!(
        ds.color_intrinsics,
        Some(Intrinsics::TUM_DEPTH.scaled_to(common::W, common::H))
    );
    // A root of chunks named after freiburg3 takes freiburg3 for every chunk.
    let root = tmp.path().join("fr3_walk");
    sequence(&root.join("c000"));
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(
        ds.color_intrinsics,
        Some(FREIBURG3_COLOR.scaled_to(common::W, common::H))
    );
    // camera.txt wins (and is scaled from its own size to the images').
    std::fs::write(
        root.join("camera.txt"),
        "# fx fy cx cy w h\n400 410 3.5 2.5 8 6\n",
    )
    .unwrap();
    let ds = Dataset::open(&root).unwrap();
    let k = ds.color_intrinsics.unwrap();
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, k.width, k.height),
        (400.0, 410.0, 3.5, 2.5, 8, 6)
    );
    assert_eq!(ds.depth_intrinsics, Some(k));
    std::fs::write(root.join("camera.txt"), "400 410 3.5\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:1: expected 6 fields (fx fy cx cy width height), found 3",
            root.join("camera.txt").display()
        )
    );
}

#[test]
fn no_association_within_tolerance_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("seq");
    sequence(&dir);
    // Ground truth far from every colour frame.
    std::fs::write(
        dir.join("groundtruth.txt"),
        "5.0 0 0 0 0 0 0 1\n5.01 0 0 0 0 0 0 1\n",
    )
    .unwrap();
    let e = Dataset::open(&dir).unwrap_err().to_string();
    let expected = format!(
        "{}:3: no colour frame of the sequence can be associated: ",
        dir.join("rgb.txt").display()
    );
    assert!(e.starts_with(&expected), "{e}");
    // A tolerance too tight for the depth offsets leaves nothing either.
    sequence(&dir);
    let tight = vidloc_data::OpenOptions {
        tum_tolerance_s: 0.0001,
        ..Default::default()
    };
    assert!(
        Dataset::open_with(&dir, &tight)
            .unwrap_err()
            .to_string()
            .contains("no depth frame within")
    );
}

#[test]
fn bad_groundtruth_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("seq");
    sequence(&dir);
    std::fs::write(dir.join("groundtruth.txt"), "# c\n1.0 0 0 0 0 0 1\n").unwrap();
    let e = Dataset::open(&dir).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:2: expected 8 fields (timestamp tx ty tz qx qy qz qw), found 7",
            dir.join("groundtruth.txt").display()
        )
    );
}

#[test]
fn several_sequences_split_by_split_files() {
    let tmp = tempfile::tempdir().unwrap();
    for name in ["a", "b", "c"] {
        sequence(&tmp.path().join(name));
    }
    let ds = Dataset::open(tmp.path()).unwrap();
    assert!(
        ds.sequences.iter().all(|s| s.split == Split::Test),
        "no split files: all test"
    );
    std::fs::write(tmp.path().join("TrainSplit.txt"), "c\na\n").unwrap();
    std::fs::write(tmp.path().join("TestSplit.txt"), "b\n").unwrap();
    let ds = Dataset::open(tmp.path()).unwrap();
    let got: Vec<(&str, Split)> = ds.sequences.iter().map(|s| (s.name.as_str(), s.split)).collect();
    assert_eq!(
        got,
        vec![("a", Split::Train), ("c", Split::Train), ("b", Split::Test)]
    );
    std::fs::write(tmp.path().join("TestSplit.txt"), "b\nzz\n").unwrap();
    let e = Dataset::open(tmp.path()).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:2: split names 'zz'",
            tmp.path().join("TestSplit.txt").display()
        )),
        "{e}"
    );
}
