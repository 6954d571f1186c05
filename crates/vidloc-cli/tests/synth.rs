//! `vidloc synth` end to end: renders a scene that `vidloc dataset check` accepts, reports its
//! rate, and refuses bad input with one-line errors.

mod common;

use common::vidloc;

#[test]
fn synth_aliased_then_dataset_check_passes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("aliased");
    let out_s = out.to_str().unwrap();
    let synth = vidloc(&[
        "synth",
        "--scene",
        "aliased",
        "--out",
        out_s,
        "--sequences",
        "3",
        "--frames",
        "40",
        "--width",
        "64",
        "--height",
        "48",
        "--seed",
        "2",
        "--quiet",
    ]);
    let stdout = String::from_utf8_lossy(&synth.stdout);
    assert!(
        synth.status.success(),
        "synth failed: {}",
        String::from_utf8_lossy(&synth.stderr)
    );
    assert!(
        stdout.contains("rendered 120 frames") && stdout.contains("frames/s"),
        "{stdout}"
    );
    assert!(stdout.contains("train 1,2, test 3"), "{stdout}");
    for f in [
        "TrainSplit.txt",
        "TestSplit.txt",
        "scene.json",
        "seq-03/frame-000039.color.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }

    let check = vidloc(&["dataset", "check", out_s]);
    assert!(
        check.status.success(),
        "dataset check failed:\n{}\n{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );
}

#[test]
fn synth_refuses_a_non_empty_directory_and_bad_options_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("taken");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "x").unwrap();
    let r = vidloc(&[
        "synth",
        "--out",
        out.to_str().unwrap(),
        "--frames",
        "5",
        "--quiet",
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("taken") && err.contains("not empty") && err.contains("--force"),
        "{err}"
    );

    let r = vidloc(&[
        "synth",
        "--out",
        dir.path().join("new").to_str().unwrap(),
        "--sequences",
        "1",
        "--quiet",
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("--sequences") && err.trim().lines().count() == 1,
        "{err}"
    );
    assert!(!dir.path().join("new").exists());

    let r = vidloc(&["synth", "--scene", "castle", "--out", "x"]);
    assert_eq!(r.status.code(), Some(2), "clap usage error");
    assert!(String::from_utf8_lossy(&r.stderr).contains("room, aliased"));
}

#[test]
fn synth_street_is_a_robotcar_dataset_that_check_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("street");
    let out_s = out.to_str().unwrap();
    let synth = vidloc(&[
        "synth",
        "--scene",
        "street",
        "--out",
        out_s,
        "--sequences",
        "3",
        "--frames",
        "6",
        "--fps",
        "5",
        "--width",
        "32",
        "--height",
        "24",
        "--quiet",
    ]);
    assert!(
        synth.status.success(),
        "synth failed: {}",
        String::from_utf8_lossy(&synth.stderr)
    );
    let stdout = String::from_utf8_lossy(&synth.stdout);
    assert!(
        stdout.contains("rendered 18 frames of 'street'") && stdout.contains("frames/s"),
        "{stdout}"
    );
    let check = vidloc(&["dataset", "check", out_s]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );
    let info = vidloc(&["dataset", "info", out_s]);
    let text = String::from_utf8_lossy(&info.stdout);
    assert!(
        text.contains("(Oxford RobotCar)") && text.contains("32x24"),
        "{text}"
    );
    // Every other image, from the VO.
    let sub = vidloc(&[
        "dataset",
        "info",
        out_s,
        "--robotcar-every-nth",
        "2",
        "--robotcar-poses",
        "vo",
    ]);
    let text = String::from_utf8_lossy(&sub.stdout);
    assert!(text.contains("train     2 sequence(s), 6 frame(s)"), "{text}");
}
