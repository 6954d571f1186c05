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

/// A PoseNet run of one epoch on the tiny room, and the room.
fn tiny_posenet(dir: &std::path::Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let data = common::tiny_room(dir, 5);
    let cfg = dir.join("posenet.toml");
    std::fs::write(
        &cfg,
        format!(
            "seed = 3\n[model]\nkind = \"posenet\"\ndropout = 0.3\n[data]\npath = \"{}\"\nresize = 30\n\
             crop = [40, 30]\n[train]\nbatch_size = 16\nepochs = 1\n",
            s(&data)
        ),
    )
    .unwrap();
    let run = dir.join("posenet");
    let out = vidloc(&["train", "--config", s(&cfg), "--out", s(&run), "--quiet"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    (run, data)
}

#[test]
fn other_methods_pose_logs_are_scored_and_bayesian_spread_includes_rotation() {
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_posenet(dir.path());
    // "Oracle": the ground truth as TUM logs, minus the last frame of each test sequence.
    let logs = dir.path().join("oracle");
    std::fs::create_dir_all(&logs).unwrap();
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let (mut test_frames, mut test_sequences) = (0, 0);
    for seq in dataset.sequences(vidloc_data::Split::Test) {
        let poses: Vec<_> = seq.frames.iter().map(|f| (f.timestamp, f.pose)).collect();
        vidloc_eval::tum::write_tum(&logs.join(format!("{}.txt", seq.name)), &poses[..poses.len() - 1])
            .unwrap();
        test_frames += seq.frames.len();
        test_sequences += 1;
    }
    let out_dir = dir.path().join("eval");
    let oracle = format!("Oracle={}", s(&logs));
    let out = vidloc(&[
        "eval",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--out",
        s(&out_dir),
        "--poses",
        &oracle,
        "--mc-samples",
        "3",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("metrics.json")).unwrap()).unwrap();
    let m = &metrics["scenes"]["room"]["Oracle"];
    assert_eq!(m["frames"], test_frames);
    assert_eq!(
        m["frames_without_estimate"], test_sequences,
        "the frames left out of the logs"
    );
    assert!(m["median_translation_m"].as_f64().unwrap() < 1e-4, "{m}");
    assert!(m["median_rotation_deg"].as_f64().unwrap() < 0.01, "{m}");
    assert!(
        metrics["scenes"]["room"]["PoseNet"]["median_translation_m"]
            .as_f64()
            .unwrap()
            > 1e-3
    );

    let csv = std::fs::read_to_string(out_dir.join("room").join("bayesian_variance.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("sequence,frame,var_x_m2,var_y_m2,var_z_m2,rotation_std_deg")
    );
    let spreads: Vec<f64> = lines
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(spreads.len(), test_frames);
    assert!(spreads.iter().all(|r| *r >= 0.0) && spreads.iter().any(|r| *r > 0.0));
}

#[test]
fn trajectories_writes_a_top_view_per_test_sequence_and_the_error_distribution() {
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_posenet(dir.path());
    let out_dir = dir.path().join("traj");
    let out = vidloc(&[
        "experiment",
        "trajectories",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--lengths",
        "5,10,500",
        "--distribution-at",
        "10",
        "--out",
        s(&out_dir),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("note: window length 500 skipped"));
    assert!(text(&out.stdout).contains("| 10 |"), "{}", text(&out.stdout));
    for f in [
        "trajectory_seq-03.png",
        "trajectory_seq-03.csv",
        "error_cdf_T10.csv",
        "error_histogram_T10.png",
    ] {
        assert!(out_dir.join(f).is_file(), "{f} missing");
    }
    let bad = vidloc(&[
        "experiment",
        "trajectories",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--lengths",
        "5,x",
    ]);
    assert_eq!(bad.status.code(), Some(2), "clap rejects a non-number");
}
