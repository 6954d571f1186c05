//! `vidloc eval` and `vidloc experiment` refuse bad input with one line naming the problem.

mod common;
use common::{error_line, fixture, s, text, vidloc};

#[test]
fn a_missing_run_directory_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("no-such-run");
    let line = error_line(&vidloc(&["eval", "--run", s(&run), "--data", s(&fixture())]));
    assert!(line.contains("no-such-run"), "{line}");
}

#[test]
fn a_missing_dataset_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("no-such-data");
    let line = error_line(&vidloc(&["eval", "--run", "x", "--data", s(&data)]));
    assert!(line.contains("no-such-data"), "{line}");
}

#[test]
fn a_malformed_poses_argument_is_explained() {
    let out = vidloc(&[
        "eval",
        "--run",
        "x",
        "--data",
        s(&fixture()),
        "--poses",
        "forest-without-dir",
    ]);
    let line = error_line(&out);
    assert!(line.contains("expected NAME=DIR"), "{line}");
}

#[test]
fn window_length_needs_a_trained_run_and_valid_lengths() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("missing-run");
    let out = vidloc(&[
        "experiment",
        "window-length",
        "--run",
        s(&run),
        "--data",
        s(&fixture()),
        "--lengths",
        "1,5",
    ]);
    assert!(error_line(&out).contains("missing-run"));
    let out = vidloc(&[
        "experiment",
        "window-length",
        "--run",
        "r",
        "--data",
        s(&fixture()),
        "--lengths",
        "1,x",
    ]);
    assert_eq!(out.status.code(), Some(2), "clap rejects a non-number");
    assert!(text(&out.stderr).contains("--lengths"));
}
