//! `vidloc dataset info|check|bench-load|cache|pose-stats` on the real fixture and on broken datasets.

mod common;

use common::{fixture, s, text, vidloc};
use std::path::{Path, PathBuf};

use vidloc_data::sevenscenes::{
    color_file_name, depth_file_name, pose_file_name, sequence_dir_name, write_color_png, write_depth_png_mm,
    write_pose_txt, write_split_file,
};
use vidloc_geometry::{CamToWorld, Pose, Quat};

/// A 7-Scenes scene: train sequence 1, test sequence 2, three 8×6 frames each; camera centres
/// (s, i/2, 1) so the spatial extent is 1m x 1m x 0m.
fn scene() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("tiny");
    std::fs::create_dir_all(&root).unwrap();
    write_split_file(&root.join("TrainSplit.txt"), &[1]).unwrap();
    write_split_file(&root.join("TestSplit.txt"), &[2]).unwrap();
    for s in [1u32, 2] {
        let dir = root.join(sequence_dir_name(s));
        std::fs::create_dir_all(&dir).unwrap();
        for i in 0..3 {
            let q = Quat::from_axis_angle([0.0, 0.0, 1.0], 0.2 * i as f64).unwrap();
            let pose = CamToWorld(Pose::new(q, [s as f64, i as f64 / 2.0, 1.0]));
            write_pose_txt(&dir.join(pose_file_name(i)), &pose).unwrap();
            write_color_png(&dir.join(color_file_name(i)), 8, 6, &[90; 8 * 6 * 3]).unwrap();
            write_depth_png_mm(&dir.join(depth_file_name(i)), 8, 6, &[1.25; 8 * 6]).unwrap();
        }
    }
    (tmp, root)
}

fn frame(root: &Path, s: u32, i: usize, suffix: &str) -> PathBuf {
    root.join(sequence_dir_name(s))
        .join(format!("frame-{i:06}.{suffix}"))
}

/// Runs `check` on a broken scene: exit 1, the problem line on stdout, one error line on stderr.
fn check_fails_with(root: &Path, expected_problem: &str) {
    let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1), "stdout: {}", text(&out.stdout));
    let stdout = text(&out.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l == format!("problem: {expected_problem}")),
        "{stdout}"
    );
    let stderr = text(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.starts_with("error: 1 problem(s) in "), "{stderr}");
}

/// Runs `info` on a broken scene: exit 2 and exactly the error line.
fn info_fails_with(root: &Path, expected: &str) {
    let out = vidloc(&["dataset", "info", root.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(text(&out.stderr), format!("error: {expected}\n"));
}

#[test]
fn info_on_the_fixture() {
    let out = vidloc(&["dataset", "info", fixture().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("7scenes-stairs-sample (7-Scenes)"), "{s}");
    assert!(s.contains("train     2 sequence(s), 6 frame(s)"), "{s}");
    assert!(s.contains("test      2 sequence(s), 6 frame(s)"), "{s}");
    assert!(
        s.lines()
            .any(|l| l.starts_with("seq-01") && l.contains("640x480")),
        "{s}"
    );
    assert!(
        s.contains("depth intrinsics  fx 585 fy 585 cx 320 cy 240 at 640x480"),
        "{s}"
    );
    assert!(s.contains("spatial extent    "), "{s}");
}

#[test]
fn check_passes_on_a_good_scene_and_reports_the_extent() {
    let (_t, root) = scene();
    let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(s.contains("spatial extent    1m x 1m x 0m"), "{s}");
    assert!(s.contains("colour sizes      8x6 (6)"), "{s}");
    assert!(s.contains("depth sizes       8x6 (6)"), "{s}");
    assert!(s.ends_with("ok: no problems\n"), "{s}");
}

#[test]
fn check_on_the_fixture() {
    let out = vidloc(&["dataset", "check", fixture().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("colour sizes      640x480 (12)"));
}

#[test]
fn missing_split_file() {
    let (_t, root) = scene();
    std::fs::remove_file(root.join("TrainSplit.txt")).unwrap();
    let expected = format!(
        "{}: missing split file (a 7-Scenes scene needs TrainSplit.txt and TestSplit.txt)",
        root.join("TrainSplit.txt").display()
    );
    info_fails_with(&root, &expected);
    let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(text(&out.stderr), format!("error: {expected}\n"));
}

#[test]
fn split_naming_a_missing_sequence() {
    let (_t, root) = scene();
    std::fs::write(root.join("TestSplit.txt"), "sequence2\r\nsequence9\r\n").unwrap();
    let split = root.join("TestSplit.txt");
    let expected = format!(
        "{}:2: split names sequence9 but {} does not exist",
        split.display(),
        root.join("seq-09").display()
    );
    check_fails_with(&root, &expected);
    info_fails_with(&root, &expected);
}

#[test]
fn missing_and_corrupt_colour_images() {
    let (_t, root) = scene();
    let missing = frame(&root, 1, 1, "color.png");
    std::fs::remove_file(&missing).unwrap();
    check_fails_with(
        &root,
        &format!(
            "{}: missing colour image (.color.png or .color.jpg)",
            missing.display()
        ),
    );
    let (_t, root) = scene();
    let corrupt = frame(&root, 2, 0, "color.png");
    std::fs::write(&corrupt, b"definitely not a PNG").unwrap();
    let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let prefix = format!("problem: {}: cannot decode image", corrupt.display());
    assert!(
        text(&out.stdout).lines().any(|l| l.starts_with(&prefix)),
        "{}",
        text(&out.stdout)
    );
}

/// A truncated image decodes into a plausible picture (the JPEG decoder fills the missing part);
/// `check` must name it, and training would refuse it the same way (see vidloc-data's tests).
#[test]
fn truncated_colour_images_are_problems() {
    for (suffix, format, what) in [
        ("color.png", ::image::ImageFormat::Png, "truncated or corrupt PNG"),
        (
            "color.jpg",
            ::image::ImageFormat::Jpeg,
            "truncated or corrupt JPEG",
        ),
    ] {
        let (_t, root) = scene();
        let png = frame(&root, 2, 0, "color.png");
        let target = frame(&root, 2, 0, suffix);
        let img = ::image::RgbImage::from_fn(64, 48, |x, y| ::image::Rgb([(x * 3) as u8, (y * 5) as u8, 90]));
        std::fs::remove_file(&png).unwrap();
        img.save_with_format(&target, format).unwrap();
        let bytes = std::fs::read(&target).unwrap();
        std::fs::write(&target, &bytes[..bytes.len().min(500) - 20]).unwrap();
        let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{}", text(&out.stdout));
        let expected = format!("problem: {}: {what}", target.display());
        assert!(
            text(&out.stdout).lines().any(|l| l.starts_with(&expected)),
            "{}",
            text(&out.stdout)
        );
    }
}

#[test]
fn eight_bit_depth() {
    let (_t, root) = scene();
    let depth = frame(&root, 1, 2, "depth.png");
    ::image::GrayImage::from_pixel(8, 6, ::image::Luma([3u8]))
        .save(&depth)
        .unwrap();
    check_fails_with(
        &root,
        &format!(
            "{}: depth image is 8-bit with 1 channel(s), expected 16-bit single-channel depth",
            depth.display()
        ),
    );
}

#[test]
fn bad_pose_files() {
    for (content, reason) in [
        (
            "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1 5\n",
            ":4: pose has 17 values, expected 16",
        ),
        (
            "1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n",
            ":3: pose value: 'nan' is not finite",
        ),
        (
            "1 0.5 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n",
            ": pose is not a rigid transform: rotation block is not orthonormal",
        ),
    ] {
        let (_t, root) = scene();
        let pose = frame(&root, 2, 1, "pose.txt");
        std::fs::write(&pose, content).unwrap();
        let out = vidloc(&["dataset", "check", root.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1));
        let prefix = format!("problem: {}{reason}", pose.display());
        assert!(
            text(&out.stdout).lines().any(|l| l.starts_with(&prefix)),
            "{prefix}\n{}",
            text(&out.stdout)
        );
    }
}

#[test]
fn empty_sequence() {
    let (_t, root) = scene();
    let dir = root.join("seq-01");
    std::fs::remove_dir_all(&dir).unwrap();
    std::fs::create_dir(&dir).unwrap();
    check_fails_with(&root, &format!("{}: sequence has no frames", dir.display()));
}

#[test]
fn cambridge_line_with_wrong_field_count() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    std::fs::create_dir(root.join("seq1")).unwrap();
    write_color_png(&root.join("seq1/frame00001.png"), 4, 4, &[0; 48]).unwrap();
    let header = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
    std::fs::write(
        root.join("dataset_train.txt"),
        format!("{header}seq1/frame00001.png 1 2 3 1 0 0\n"),
    )
    .unwrap();
    std::fs::write(
        root.join("dataset_test.txt"),
        format!("{header}seq1/frame00001.png 1 2 3 1 0 0 0\n"),
    )
    .unwrap();
    check_fails_with(
        root,
        &format!(
            "{}:4: expected 8 fields (image X Y Z W P Q R), found 7",
            root.join("dataset_train.txt").display()
        ),
    );
}

#[test]
fn tum_without_association() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::create_dir(dir.join("rgb")).unwrap();
    write_color_png(&dir.join("rgb/1.0.png"), 4, 4, &[0; 48]).unwrap();
    std::fs::write(dir.join("rgb.txt"), "# colour\n1.0 rgb/1.0.png\n").unwrap();
    std::fs::write(
        dir.join("groundtruth.txt"),
        "3.0 0 0 0 0 0 0 1\n3.01 0 0 0 0 0 0 1\n",
    )
    .unwrap();
    let expected = format!(
        "{}:2: no colour frame of the sequence can be associated: no ground truth on both sides of t = 1.000000 s",
        dir.join("rgb.txt").display()
    );
    check_fails_with(dir, &expected);
}

#[test]
fn unknown_layout_and_missing_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let out = vidloc(&["dataset", "info", tmp.path().to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).starts_with(&format!(
        "error: {}: no known dataset layout",
        tmp.path().display()
    )));
    let missing = tmp.path().join("nope");
    // A path that is not there is an error of the command (exit 2), not a problem found.
    let out = vidloc(&["dataset", "check", "--data", missing.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        text(&out.stderr),
        format!("error: {}: no such file or directory\n", missing.display())
    );
}

#[test]
fn bench_load_reports_both_passes() {
    let (_t, root) = scene();
    let out = vidloc(&[
        "dataset",
        "bench-load",
        root.to_str().unwrap(),
        "--shorter-side",
        "6",
        "--crop",
        "4",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let s = text(&out.stdout);
    assert!(
        s.contains("tiny train split: 3 frames, stored 8x6 rgb, tensors 3x4x4"),
        "{s}"
    );
    assert!(
        s.lines()
            .any(|l| l.starts_with("first pass (decode)") && l.ends_with("frames/s")),
        "{s}"
    );
    assert!(
        s.lines()
            .any(|l| l.starts_with("cached pass") && l.ends_with("frames/s")),
        "{s}"
    );
}

#[test]
fn cache_lists_the_entries_and_clean_removes_the_stale_ones() {
    let (_t, root) = scene();
    // The load bench writes its cache where training would (it uses a throw-away one unless told).
    let cache = root.join(".vidloc-cache");
    let bench = vidloc(&[
        "dataset",
        "bench-load",
        s(&root),
        "--shorter-side",
        "6",
        "--crop",
        "4",
        "--cache",
        s(&cache),
    ]);
    assert!(bench.status.success(), "{}", text(&bench.stderr));
    let list = |extra: &[&str]| {
        let mut args = vec!["dataset", "cache", "--data", s(&root)];
        args.extend_from_slice(extra);
        let out = vidloc(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stdout)
    };
    let listing = list(&[]);
    assert!(
        listing.contains("1 entries") && listing.contains("current"),
        "{listing}"
    );
    assert!(listing.contains("train rgb 8x6 (3 frames)"), "{listing}");
    // An edited training image makes the cache stale; --clean removes it.
    std::thread::sleep(std::time::Duration::from_millis(20));
    write_color_png(&frame(&root, 1, 0, "color.png"), 8, 6, &[10; 8 * 6 * 3]).unwrap();
    let listing = list(&[]);
    assert!(
        listing.contains("stale") && listing.contains("`--clean` removes them"),
        "{listing}"
    );
    let cleaned = list(&["--clean"]);
    assert!(cleaned.contains("removed 1 entries"), "{cleaned}");
    assert!(list(&[]).contains("0 entries"));
    // --all needs --clean.
    let out = vidloc(&["dataset", "cache", "--data", s(&root), "--all"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn pose_stats_writes_training_statistics() {
    let (t, root) = scene();
    let out_path = t.path().join("stats.json");
    let out = vidloc(&[
        "dataset",
        "pose-stats",
        root.to_str().unwrap(),
        "--output",
        out_path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    // Training sequence 1 only: x = 1 for every frame, y = 0, 0.5, 1.
    assert_eq!(json["mean"][0].as_f64(), Some(1.0));
    assert!((json["mean"][1].as_f64().unwrap() - 0.5).abs() < 1e-12);
    assert_eq!(json["std"][0].as_f64(), Some(0.0));
}

/// A COLMAP project with two 4-frame walks, one of them test by `split.txt`.
fn colmap_project(root: &Path) {
    std::fs::create_dir_all(root.join("sparse/0")).unwrap();
    std::fs::write(root.join("sparse/0/cameras.txt"), "1 SIMPLE_PINHOLE 8 6 7 4 3\n").unwrap();
    let mut images = String::from("# IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME\n");
    for (k, walk) in ["walk1", "walk2"].iter().enumerate() {
        let dir = root.join("images").join(walk);
        std::fs::create_dir_all(&dir).unwrap();
        for i in 0..4 {
            let name = format!("{i:03}.png");
            vidloc_data::sevenscenes::write_color_png(&dir.join(&name), 8, 6, &[128; 8 * 6 * 3]).unwrap();
            images += &format!("{} 1 0 0 0 {i} 0 0 1 {walk}/{name}\n\n", k * 4 + i + 1);
        }
    }
    std::fs::write(root.join("sparse/0/images.txt"), images).unwrap();
    std::fs::write(root.join("split.txt"), "test walk2\n").unwrap();
}

#[test]
fn own_data_through_info_and_check() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    colmap_project(&root);
    let out = vidloc(&["dataset", "info", s(&root)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let info = text(&out.stdout);
    assert!(info.contains("garden (COLMAP text model)"), "{info}");
    assert!(info.contains("train     1 sequence(s), 4 frame(s)"), "{info}");
    assert!(info.contains("test      1 sequence(s), 4 frame(s)"), "{info}");
    assert!(
        info.contains("colour intrinsics fx 7 fy 7 cx 4 cy 3 at 8x6"),
        "{info}"
    );
    // Positions −Rᵀt with R = I, t = (i, 0, 0): x from −3 to 0, in COLMAP's own units.
    assert!(
        info.contains(
            "spatial extent    3.00 x 0.00 x 0.00 units (unscaled: no metric scale; add `scale F` to split.txt)"
        ),
        "{info}"
    );
    assert!(
        info.contains("colour lens       pinhole (no distortion)"),
        "{info}"
    );
    let out = vidloc(&["dataset", "check", s(&root)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).ends_with("ok: no problems\n"));

    let images = root.join("sparse/0/images.txt");
    let bad = std::fs::read_to_string(&images)
        .unwrap()
        .replace("3 1 0 0 0 2 0 0 1", "3 1 0 0 0 2 0 0 9");
    std::fs::write(&images, bad).unwrap();
    let out = vidloc(&["dataset", "check", s(&root)]);
    assert_eq!(out.status.code(), Some(1));
    let report = text(&out.stdout);
    assert!(
        report.contains(&format!("problem: {}:6: camera 9 is not in", images.display())),
        "{report}"
    );
}

#[test]
fn own_data_info_shows_the_lens_and_the_metric_scale() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    colmap_project(&root);
    std::fs::write(
        root.join("sparse/0/cameras.txt"),
        "1 OPENCV 8 6 7 7 4 3 -0.1 0.01 0.001 -0.002\n",
    )
    .unwrap();
    std::fs::write(root.join("split.txt"), "test walk2\nscale 0.5\n").unwrap();
    let out = vidloc(&["dataset", "info", s(&root)]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let info = text(&out.stdout);
    assert!(
        info.contains(
            "colour lens       OPENCV k1 -0.1 k2 0.01 p1 0.001 p2 -0.002 (frames are undistorted at decode"
        ),
        "{info}"
    );
    // x from −3 to 0 model units, 0.5 m each.
    assert!(info.contains("spatial extent    1.5m x 0m x 0m  ("), "{info}");
    assert!(info.contains("metric scale      0.5 m per model unit"), "{info}");
}
