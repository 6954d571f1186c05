//! TUM logs, the error CSV, the Table-1 Markdown and atomic writing.

mod common;
use common::*;
use vidloc_eval::tum::{read_tum, write_estimates_tum};
use vidloc_eval::{MetricsFile, SceneInfo, format_cell, format_extent, markdown_table, write_errors_csv};
use vidloc_geometry::Quat;

#[test]
fn tum_log_is_scalar_last_and_omits_frames_without_estimate() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let est = pose(yaw(90.0), [1.0, 2.0, 3.0]);
    let seq = sequence("seq-01", &[(t, Some(est)), (t, None), (t, Some(t))]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sub/seq-01.txt");
    write_estimates_tum(&path, &seq).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(
        lines[0],
        "0.000000 1.000000000 2.000000000 3.000000000 0.000000000 0.000000000 0.707106781 0.707106781"
    );
    assert!(lines[1].starts_with("0.066667 "));
    let back = read_tum(&path).unwrap();
    assert_eq!(back.len(), 2);
    assert!(vidloc_geometry::rotation_error_deg(back[0].1.orientation(), yaw(90.0)) < 1e-6);
}

#[test]
fn a_malformed_tum_line_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.txt");
    std::fs::write(&path, "# header\n0 1 2 3 0 0 0 1\n0.1 1 2 3 0 0 1\n").unwrap();
    let e = read_tum(&path).unwrap_err().to_string();
    assert!(e.contains("bad.txt:3:") && e.contains("expected 8 values"), "{e}");
}

#[test]
fn error_csv_has_one_row_per_frame_and_empty_errors_without_estimate() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let est = pose(yaw(90.0), [0.0, 0.3, 0.4]);
    let m = method("PoseNet", vec![sequence("seq-02", &[(t, Some(est)), (t, None)])]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("errors.csv");
    write_errors_csv(&path, &[m]).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(
        lines[0],
        "method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate"
    );
    assert_eq!(lines[1], "PoseNet,seq-02,0,0.000000,0.500000,90.000000,true");
    assert_eq!(lines[2], "PoseNet,seq-02,1,0.033333,,,false");
}

#[test]
fn table_cells_and_extent_look_like_the_papers() {
    assert_eq!(format_cell(Some(0.2512), Some(5.34)), "0.25m, 5.3°");
    assert_eq!(format_cell(None, None), "–");
    assert_eq!(format_cell(Some(f64::INFINITY), Some(f64::INFINITY)), "∞");
    assert_eq!(format_extent([2.5, 2.0, 1.5]), "2.5x2x1.5m");
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let off = pose(yaw(10.0), [0.3, 0.0, 0.0]);
    let mut metrics = MetricsFile::default();
    metrics.add_scene(
        "room",
        &[method(
            "PoseNet",
            vec![sequence("s", &[(t, Some(off)), (t, Some(off)), (t, None)])],
        )],
    );
    // Half the frames without an estimate: the all-frames median is infinite.
    metrics.add_scene(
        "twin",
        &[method(
            "PoseNet",
            vec![sequence("s", &[(t, Some(off)), (t, None)])],
        )],
    );
    let scene = SceneInfo {
        name: "room".into(),
        train_frames: 400,
        test_frames: 3,
        extent_m: [2.5, 2.0, 1.5],
        units: vidloc_data::LengthUnit::Metres,
    };
    let twin = SceneInfo {
        name: "twin".into(),
        test_frames: 2,
        ..scene.clone()
    };
    let table = markdown_table(&[scene, twin], &["PoseNet".into(), "VidLoc".into()], &metrics);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[0],
        "| Scene | Train | Test | Spatial extent | PoseNet | VidLoc |"
    );
    assert_eq!(
        lines[2],
        "| room | 400 | 3 | 2.5x2x1.5m | 0.30m, 10.0° (1/3 none) | – |"
    );
    assert_eq!(lines[3], "| twin | 400 | 2 | 2.5x2x1.5m | ∞ (1/2 none) | – |");
    assert_eq!(lines[4], "| Average | | | | ∞ | – |");
}

#[test]
fn a_write_that_cannot_happen_names_the_file_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("plain-file");
    std::fs::write(&blocker, "x").unwrap();
    let target = blocker.join("errors.csv");
    let e = write_errors_csv(&target, &[]).unwrap_err().to_string();
    assert!(e.contains("plain-file"), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn scene_info_of_the_real_stairs_sample() {
    let root = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample"
    ));
    let ds = vidloc_data::Dataset::open(root).unwrap();
    let info = vidloc_eval::scene_info(&ds);
    assert_eq!((info.train_frames, info.test_frames), (6, 6));
    assert!(info.extent_m.iter().all(|e| *e >= 0.0 && *e < 5.0), "{info:?}");
    let seq = ds.sequences(vidloc_data::Split::Test).next().unwrap();
    let est: Vec<_> = seq.frames.iter().map(|f| Some(f.pose)).collect();
    let r = vidloc_eval::sequence_result(seq, &est).unwrap();
    assert!(r.frames.iter().all(|f| f.error().unwrap().translation_m == 0.0));
    assert!(
        vidloc_eval::sequence_result(seq, &est[1..])
            .unwrap_err()
            .to_string()
            .contains("frames but")
    );
}
