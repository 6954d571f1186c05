//! `vidloc eval` and `vidloc experiment` refuse bad input with one line naming the problem.

use std::process::Command;

const STAIRS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/fixtures/7scenes-stairs-sample"
);

fn vidloc(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_one_line_error(stderr: &str, needle: &str) {
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {stderr}");
    assert!(
        lines[0].starts_with("error: ") && lines[0].contains(needle),
        "{stderr}"
    );
}

#[test]
fn a_missing_run_directory_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("no-such-run");
    let (code, err) = vidloc(&["eval", "--run", run.to_str().unwrap(), "--data", STAIRS]);
    assert_eq!(code, 1);
    assert_one_line_error(&err, "no-such-run");
}

#[test]
fn a_missing_dataset_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("no-such-data");
    let (code, err) = vidloc(&["eval", "--run", "x", "--data", data.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert_one_line_error(&err, "no-such-data");
}

#[test]
fn a_malformed_poses_argument_is_explained() {
    let (code, err) = vidloc(&[
        "eval",
        "--run",
        "x",
        "--data",
        STAIRS,
        "--poses",
        "forest-without-dir",
    ]);
    assert_eq!(code, 1);
    assert_one_line_error(&err, "expected NAME=DIR");
}

#[test]
fn window_length_needs_a_trained_run_and_valid_lengths() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("missing-run");
    let (code, err) = vidloc(&[
        "experiment",
        "window-length",
        "--run",
        run.to_str().unwrap(),
        "--data",
        STAIRS,
        "--lengths",
        "1,5",
    ]);
    assert_eq!(code, 1);
    assert_one_line_error(&err, "missing-run");
    let (code, err) = vidloc(&[
        "experiment",
        "window-length",
        "--run",
        "r",
        "--data",
        STAIRS,
        "--lengths",
        "1,x",
    ]);
    assert_eq!(code, 2, "clap rejects a non-number: {err}");
    assert!(err.contains("--lengths"), "{err}");
}
