//! Bad datasets: each gives one clear error naming the file (and line), never a panic.

mod common;

use common::{frame_file, small_scene};
use vidloc_data::clips::{ClipSpec, sequence_clips};
use vidloc_data::image::{load_depth_m, load_rgb};
use vidloc_data::summary::check;
use vidloc_data::{Dataset, OpenOptions, Split};

fn open_err(root: &std::path::Path) -> String {
    Dataset::open(root).unwrap_err().to_string()
}

#[test]
fn missing_split_file() {
    let (_t, root) = small_scene();
    std::fs::remove_file(root.join("TestSplit.txt")).unwrap();
    let e = open_err(&root);
    assert!(
        e.starts_with(&root.join("TestSplit.txt").display().to_string()),
        "{e}"
    );
    assert!(e.contains("missing split file"), "{e}");
}

#[test]
fn split_naming_a_missing_sequence() {
    let (_t, root) = small_scene();
    std::fs::write(root.join("TrainSplit.txt"), "sequence1\r\n\r\nsequence7\r\n").unwrap();
    let e = open_err(&root);
    let expected = format!(
        "{}:3: split names sequence7 but ",
        root.join("TrainSplit.txt").display()
    );
    assert!(e.starts_with(&expected), "{e}");
    assert!(e.contains("seq-07 does not exist"), "{e}");
}

#[test]
fn bad_split_line() {
    let (_t, root) = small_scene();
    std::fs::write(root.join("TestSplit.txt"), "sequence2\nseq-03\n").unwrap();
    let e = open_err(&root);
    assert_eq!(
        e,
        format!(
            "{}:2: 'seq-03' is not a sequence name like 'sequence1'",
            root.join("TestSplit.txt").display()
        )
    );
}

#[test]
fn missing_colour_image() {
    let (_t, root) = small_scene();
    let png = frame_file(&root, 2, 1, "color.png");
    std::fs::remove_file(&png).unwrap();
    let e = open_err(&root);
    assert_eq!(
        e,
        format!(
            "{}: missing colour image (.color.png or .color.jpg)",
            png.display()
        )
    );
}

#[test]
fn corrupt_colour_image() {
    let (_t, root) = small_scene();
    let png = frame_file(&root, 1, 2, "color.png");
    std::fs::write(&png, b"\x89PNG\r\n\x1a\n garbage").unwrap();
    // Opening lists files and parses poses only; decoding and `check` find the corruption.
    let ds = Dataset::open(&root).unwrap();
    let frame = ds.frames(Split::Train).find(|f| f.color == png).unwrap();
    // A PNG signature followed by garbage has no IEND chunk: refused before decoding.
    let e = load_rgb(&frame.color).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}: truncated or corrupt PNG", png.display())),
        "{e}"
    );
    let report = check(&root, &OpenOptions::default()).unwrap();
    assert_eq!(report.problems.len(), 1, "{:?}", report.problems);
    assert!(
        report.problems[0]
            .to_string()
            .starts_with(&png.display().to_string())
    );
}

#[test]
fn eight_bit_depth_where_sixteen_is_expected() {
    let (_t, root) = small_scene();
    let depth = frame_file(&root, 2, 0, "depth.png");
    ::image::GrayImage::from_pixel(common::W, common::H, ::image::Luma([100u8]))
        .save(&depth)
        .unwrap();
    let e = load_depth_m(&depth).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: depth image is 8-bit with 1 channel(s), expected 16-bit single-channel depth",
            depth.display()
        )
    );
    let report = check(&root, &OpenOptions::default()).unwrap();
    assert_eq!(report.problems.len(), 1);
    assert_eq!(report.problems[0].to_string(), e);
}

#[test]
fn pose_with_wrong_number_of_values() {
    let (_t, root) = small_scene();
    let pose = frame_file(&root, 1, 1, "pose.txt");
    std::fs::write(&pose, "1 0 0 0\r\n0 1 0 0\r\n0 0 1 0\r\n0 0 1\r\n").unwrap();
    assert_eq!(
        open_err(&root),
        format!("{}:4: pose has 15 values, expected 16", pose.display())
    );
}

#[test]
fn pose_with_nan() {
    let (_t, root) = small_scene();
    let pose = frame_file(&root, 1, 0, "pose.txt");
    std::fs::write(&pose, "1 0 0 0\n0 1 0 NaN\n0 0 1 0\n0 0 0 1\n").unwrap();
    assert_eq!(
        open_err(&root),
        format!("{}:2: pose value: 'NaN' is not finite", pose.display())
    );
}

#[test]
fn pose_that_is_not_a_rotation() {
    let (_t, root) = small_scene();
    let pose = frame_file(&root, 2, 2, "pose.txt");
    std::fs::write(&pose, "2 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n").unwrap();
    let e = open_err(&root);
    assert!(
        e.starts_with(&format!("{}: pose is not a rigid transform: ", pose.display())),
        "{e}"
    );
    assert!(e.contains("not orthonormal"), "{e}");
    // A reflection is refused too.
    std::fs::write(&pose, "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n").unwrap();
    assert!(open_err(&root).contains("determinant"));
}

#[test]
fn empty_sequence() {
    let (_t, root) = small_scene();
    let dir = root.join("seq-02");
    for entry in std::fs::read_dir(&dir).unwrap() {
        std::fs::remove_file(entry.unwrap().path()).unwrap();
    }
    assert_eq!(
        open_err(&root),
        format!("{}: sequence has no frames", dir.display())
    );
}

#[test]
fn clip_longer_than_the_sequence() {
    let (_t, root) = small_scene();
    let ds = Dataset::open(&root).unwrap();
    let seq = ds.sequences(Split::Test).next().unwrap();
    let e = sequence_clips(
        seq,
        &ClipSpec {
            length: 4,
            stride: 1,
            skip: 1,
        },
    )
    .unwrap_err()
    .to_string();
    assert_eq!(
        e,
        "sequence seq-02 (test): clip of 4 frames with skip 1 spans 4 frames, longer than the sequence (3 frames)"
    );
}

#[test]
fn check_lists_every_problem() {
    let (_t, root) = small_scene();
    std::fs::write(frame_file(&root, 1, 0, "pose.txt"), "1 2 3\n").unwrap();
    std::fs::write(frame_file(&root, 2, 1, "color.png"), b"not an image").unwrap();
    std::fs::remove_file(frame_file(&root, 2, 2, "depth.png")).unwrap();
    let report = check(&root, &OpenOptions::default()).unwrap();
    let text: Vec<String> = report.problems.iter().map(|p| p.to_string()).collect();
    assert_eq!(text.len(), 3, "{text:?}");
    assert!(
        text.iter()
            .any(|t| t.contains("seq-01/frame-000000.pose.txt:1: pose has 3 values"))
    );
    assert!(
        text.iter()
            .any(|t| t.contains("seq-02/frame-000001.color.png: cannot decode image"))
    );
    assert!(
        text.iter()
            .any(|t| t.contains("seq-02/frame-000002.depth.png: missing depth image"))
    );
    // The frames that could be read are still summarised.
    assert_eq!(report.summary.frames(Split::Train), 2);
    assert_eq!(report.summary.frames(Split::Test), 2);
}

#[test]
fn scene_json_frame_rate_sets_timestamps_and_a_bad_one_is_refused() {
    let (_t, root) = small_scene();
    let intrinsics =
        r#""intrinsics": {"fx": 58.5, "fy": 58.5, "cx": 31.5, "cy": 23.5, "width": 64, "height": 48}"#;
    std::fs::write(
        root.join("scene.json"),
        format!("{{{intrinsics}, \"frame_rate_hz\": 4.0}}"),
    )
    .unwrap();
    let ds = Dataset::open(&root).unwrap();
    let times: Vec<f64> = ds.sequences[0]
        .frames
        .iter()
        .take(2)
        .map(|f| f.timestamp)
        .collect();
    assert_eq!(times, [0.0, 0.25]);

    std::fs::write(
        root.join("scene.json"),
        format!("{{{intrinsics}, \"frame_rate_hz\": -1}}"),
    )
    .unwrap();
    let e = open_err(&root);
    assert!(
        e.starts_with(&root.join("scene.json").display().to_string()),
        "{e}"
    );
    assert!(e.contains("frame_rate_hz must be positive"), "{e}");
}
