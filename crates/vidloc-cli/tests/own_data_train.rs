//! Training on data nobody tuned the recipe on: frames of any orientation (a portrait video under
//! a landscape recipe trains and predicts, on portrait and landscape frames), sequences shorter
//! than a clip (trained on shorter clips, never a failed run), a budget in Adam steps
//! (`train.min_steps` / `train.max_steps`), a retry after a failed start, and `curves.png`.

mod common;

use common::{s, text, tiny_room, vidloc};
use std::path::{Path, PathBuf};

fn config(dir: &Path, data: &Path, kind: &str, epochs: usize, extra: &str) -> PathBuf {
    let path = dir.join(format!("{kind}.toml"));
    let text = format!(
        "seed = 3\n[model]\nkind = \"{kind}\"\nhidden_size = 16\ndropout = 0.1\n\
         [data]\npath = \"{}\"\nresize = 30\ncrop = [36, 27]\n\
         [clip]\nlength = 6\nstride = 3\n\
         [train]\nbatch_size = 8\nlearning_rate = 2e-3\nepochs = {epochs}\n{extra}",
        s(data)
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn train(cfg: &Path, run: &Path, more: &[&str]) -> std::process::Output {
    let mut args = vec!["train", "--config", s(cfg), "--out", s(run), "--quiet"];
    args.extend_from_slice(more);
    vidloc(&args)
}

fn trained(cfg: &Path, run: &Path, more: &[&str]) {
    let out = train(cfg, run, more);
    assert!(out.status.success(), "vidloc train failed: {}", text(&out.stderr));
}

fn log_of(run: &Path) -> String {
    std::fs::read_to_string(run.join("train.log")).unwrap()
}

fn metrics(run: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(run.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn recorded_crop(run: &Path) -> Vec<i64> {
    let value: toml::Table =
        toml::from_str(&std::fs::read_to_string(run.join("config.toml")).unwrap()).unwrap();
    value["data"]["crop"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_integer().unwrap())
        .collect()
}

/// A tiny room rendered at `width × height` into `dir/name`.
fn room(dir: &Path, name: &str, width: u32, height: u32) -> PathBuf {
    let data = dir.join(name);
    let opts = vidloc_synth::SynthOptions {
        seed: 5,
        sequences: 3,
        frames: 40,
        width,
        height,
        ..vidloc_synth::SynthOptions::default()
    };
    vidloc_synth::render_scene(vidloc_synth::Preset::Room, &opts, &data, &|| {}).unwrap();
    data
}

fn predict(run: &Path, input: &Path, out: &Path) -> Vec<serde_json::Value> {
    let result = vidloc(&["predict", "--run", s(run), "--input", s(input), "--out", s(out)]);
    assert!(
        result.status.success(),
        "predict failed: {}",
        text(&result.stderr)
    );
    std::fs::read_to_string(out.join("frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn a_portrait_video_trains_under_a_landscape_recipe_and_predicts_any_orientation() {
    let tmp = tempfile::tempdir().unwrap();
    // 30×40 portrait frames; the recipe's crop is 36×27 landscape (the shipped configs' shape).
    let portrait = room(tmp.path(), "portrait", 30, 40);
    for kind in ["posenet", "vidloc"] {
        let run = tmp.path().join(format!("run-{kind}"));
        trained(&config(tmp.path(), &portrait, kind, 2, ""), &run, &[]);
        assert_eq!(
            recorded_crop(&run),
            [27, 36],
            "the crop is recorded in the frames' orientation"
        );
        assert!(
            log_of(&run).contains("data.crop 36x27 turned to 27x36"),
            "{}",
            log_of(&run)
        );
        let seq = portrait.join("seq-03");
        let poses = predict(&run, &seq, &tmp.path().join(format!("pred-{kind}")));
        assert_eq!(poses.len(), 40);
        // Landscape frames through the portrait run: stored to cover its 27×36 input, centre cut.
        let landscape = room(tmp.path(), &format!("landscape-{kind}"), 40, 30);
        let poses = predict(
            &run,
            &landscape.join("seq-03"),
            &tmp.path().join(format!("pred-l-{kind}")),
        );
        assert_eq!(poses.len(), 40);
    }
    // A square frame under a 4:3 crop: stored at the crop's width, never "crop larger than frame".
    let square = room(tmp.path(), "square", 32, 32);
    let run = tmp.path().join("run-square");
    trained(&config(tmp.path(), &square, "posenet", 1, ""), &run, &[]);
    assert_eq!(recorded_crop(&run), [36, 27]);
}

#[test]
fn sequences_shorter_than_a_clip_train_on_shorter_clips_and_evaluate() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    // 60-frame walks, 54 trained on after the validation tail: a 100-frame clip fits none.
    let run = tmp.path().join("vidloc");
    trained(
        &config(tmp.path(), &data, "vidloc", 2, "").to_path_buf(),
        &run,
        &["--set", "clip.length=100"],
    );
    let log = log_of(&run);
    assert!(
        log.contains("54 frames trained on, fewer than a clip of 100 frames")
            && log.contains("clips of 54 frames"),
        "{log}"
    );
    assert_eq!(metrics(&run).len(), 2);
    // Evaluation windows of the run's 100 frames over 60-frame test walks.
    let out = vidloc(&[
        "eval",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--out",
        s(&tmp.path().join("eval")),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn the_budget_is_counted_in_steps_and_curves_are_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    // 2 walks × 54 frames trained on, batches of 8: 14 steps an epoch.
    let raised = tmp.path().join("raised");
    trained(
        &config(tmp.path(), &data, "posenet", 1, "min_steps = 30\n"),
        &raised,
        &[],
    );
    let m = metrics(&raised);
    assert_eq!(m.len(), 3, "1 epoch raised to 3 to reach 30 steps");
    assert_eq!(m[2]["steps"], 42);
    assert!(
        log_of(&raised)
            .contains("budget: 3 epochs of 14 steps = 42 Adam steps (raised from train.epochs = 1"),
        "{}",
        log_of(&raised)
    );
    let lowered = tmp.path().join("lowered");
    trained(
        &config(tmp.path(), &data, "posenet", 9, "max_steps = 20\n"),
        &lowered,
        &[],
    );
    assert_eq!(
        metrics(&lowered).len(),
        2,
        "9 epochs lowered to 2 to stay within 20 steps"
    );
    for run in [&raised, &lowered] {
        let png = std::fs::read(run.join("curves.png")).unwrap();
        assert_eq!(&png[1..4], b"PNG");
    }
}

#[test]
fn a_failed_start_can_be_retried_but_a_trained_run_is_protected() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 5);
    let cfg = config(tmp.path(), &data, "posenet", 1, "");
    let run = tmp.path().join("run");
    // What a start that failed before its first epoch leaves behind.
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("config.toml"), "seed = 99\n").unwrap();
    std::fs::write(run.join("train.log"), "[     0.0s] training sequence … failed\n").unwrap();
    trained(&cfg, &run, &[]);
    assert_eq!(metrics(&run).len(), 1);
    // Now it has checkpoints: a plain rerun is refused, --resume continues it.
    let out = train(&cfg, &run, &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("pass --resume"),
        "{}",
        text(&out.stderr)
    );
    trained(&cfg, &run, &["--resume"]);
}

/// The first walk of a tiny room as a `transforms.json` capture with OPENCV lens distortion, in
/// `dir/capture` (frames in `walk/`), and the same images in a plain folder `dir/raw`.
fn distorted_capture(dir: &Path) -> (PathBuf, PathBuf) {
    let room = tiny_room(dir, 5);
    let (capture, raw) = (dir.join("capture"), dir.join("raw"));
    std::fs::create_dir_all(capture.join("walk")).unwrap();
    std::fs::create_dir_all(&raw).unwrap();
    let mut frames = Vec::new();
    for i in 0..60 {
        let name = format!("frame-{i:06}.color.png");
        let src = room.join("seq-01").join(&name);
        std::fs::copy(&src, capture.join("walk").join(&name)).unwrap();
        std::fs::copy(&src, raw.join(&name)).unwrap();
        let pose = std::fs::read_to_string(room.join(format!("seq-01/frame-{i:06}.pose.txt"))).unwrap();
        let rows: Vec<Vec<f64>> = pose
            .lines()
            .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
            .collect();
        // OpenCV camera axes → OpenGL's (the y and z columns negated).
        let gl: Vec<Vec<f64>> = rows.iter().map(|r| vec![r[0], -r[1], -r[2], r[3]]).collect();
        frames.push(serde_json::json!({"file_path": format!("walk/{name}"), "transform_matrix": gl}));
    }
    let doc = serde_json::json!({
        "camera_model": "OPENCV", "fl_x": 36.6, "fl_y": 36.6, "cx": 20.0, "cy": 15.0, "w": 40, "h": 30,
        "k1": 0.2, "k2": -0.05, "p1": 0.002, "p2": -0.001, "frames": frames,
    });
    std::fs::write(capture.join("transforms.json"), doc.to_string()).unwrap();
    (capture, raw)
}

/// A run trained on a distorted capture records its lens (`lens.json`); new frames of that
/// camera — here the same images in a plain folder — are undistorted by `predict` as training
/// undistorted them, so they get the poses the dataset's own sequence gets.
#[test]
fn new_frames_of_a_distorted_camera_are_undistorted_like_the_training_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let (capture, raw) = distorted_capture(tmp.path());
    let run = tmp.path().join("run");
    trained(&config(tmp.path(), &capture, "posenet", 1, ""), &run, &[]);
    let lens: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("lens.json")).unwrap()).unwrap();
    assert_eq!(lens["distortion"]["model"], "OPENCV", "{lens}");
    let poses = |records: Vec<serde_json::Value>| -> Vec<serde_json::Value> {
        records.into_iter().map(|r| r["pose"].clone()).collect()
    };
    let of_dataset = poses(predict(&run, &capture, &tmp.path().join("pred-dataset")));
    let of_folder = poses(predict(&run, &raw, &tmp.path().join("pred-folder")));
    assert_eq!(of_dataset.len(), 60);
    assert_eq!(
        of_folder, of_dataset,
        "folder frames undistorted as the dataset's"
    );
    // Without the recorded lens the folder's frames reach the network distorted. (Removing it is
    // a damaged run until the run's checksums are rewritten.)
    std::fs::remove_file(run.join("lens.json")).unwrap();
    let refused = vidloc(&[
        "predict",
        "--run",
        s(&run),
        "--input",
        s(&raw),
        "--out",
        s(&tmp.path().join("x")),
    ]);
    assert!(
        text(&refused.stderr).contains("lens.json"),
        "{}",
        text(&refused.stderr)
    );
    vidloc_nn::checkpoint::seal_run(&run).unwrap();
    let raw_poses = poses(predict(&run, &raw, &tmp.path().join("pred-raw")));
    assert_ne!(raw_poses, of_dataset);
}
