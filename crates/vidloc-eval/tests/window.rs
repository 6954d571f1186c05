//! The window-length study keeps the frame set fixed across lengths.

mod common;
use common::*;
use vidloc_eval::window::{usable_lengths, window_markdown, window_study, write_window_csv};
use vidloc_geometry::Quat;

#[test]
fn lengths_longer_than_a_test_sequence_are_skipped_with_a_note() {
    let (keep, notes) = usable_lengths(&[1, 200, 5, 5, 50], &[120, 80]);
    assert_eq!(keep, vec![1, 5, 50]);
    assert_eq!(
        notes,
        vec!["window length 200 skipped: the shortest test sequence has 80 frames".to_string()]
    );
}

#[test]
fn results_over_different_frames_are_refused() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let off = |d: f64| pose(Quat::IDENTITY, [d, 0.0, 0.0]);
    let full = method(
        "VidLoc",
        vec![sequence("s", &[(t, Some(off(0.4))), (t, Some(off(0.2)))])],
    );
    let better = method(
        "VidLoc",
        vec![sequence("s", &[(t, Some(off(0.1))), (t, Some(off(0.1)))])],
    );
    let partial = method("VidLoc", vec![sequence("s", &[(t, Some(off(0.1))), (t, None)])]);
    let rows = window_study(&[(1, full.clone()), (10, better)]).unwrap();
    assert!((rows[0].metrics.median_translation_m.unwrap() - 0.3).abs() < 1e-12);
    assert!((rows[1].metrics.median_translation_m.unwrap() - 0.1).abs() < 1e-12);
    let e = window_study(&[(1, full), (10, partial)]).unwrap_err().to_string();
    assert!(e.contains("frame set must be the same"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("window.csv");
    write_window_csv(&path, &rows).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text.lines().nth(2).unwrap(),
        "10,2,0.100000,0.100000,0.000000,0.000000,0.000"
    );
    assert!(window_markdown(&rows).contains("| 10 | 2 | 0.100 m | 0.00° |"));
}
