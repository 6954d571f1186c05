//! `vidloc predict`: the same frames give the same poses from a folder, a list file, a dataset
//! sequence and standard input; `--score` gives `vidloc eval`'s numbers; bad input is one line.

mod common;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

use common::{error_line, s, text, tiny_vidloc, vidloc};

/// The pose columns (tx … qw) of a TUM log, one entry per estimated frame.
fn poses(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_once(' ').unwrap().1.to_string())
        .collect()
}

fn predict(run: &Path, input: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["predict", "--run", s(run), "--input", input, "--out", s(out)];
    args.extend_from_slice(extra);
    vidloc(&args)
}

fn records(out: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(out.join("frames.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn every_input_kind_gives_the_same_poses_and_score_matches_eval() {
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_vidloc(dir.path());
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    let seq_dir = data.join(&seq.name);
    let n = seq.frames.len();

    // Sequence directory, streaming with a lag of 3.
    let by_seq = dir.path().join("by-seq");
    let out = predict(&run, s(&seq_dir), &by_seq, &["--lag", "3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let reference = poses(&by_seq.join("poses.txt"));
    assert_eq!(reference.len(), n, "a pose per frame");
    assert!(!by_seq.join("poses.txt.partial").exists());
    // Without --score: the estimated trajectory, from above and per axis.
    for file in ["plots/top.png", "plots/axes.png"] {
        assert!(by_seq.join(file).is_file(), "{file}");
    }

    // A folder holding copies of the colour images (and depth, paired by the naming rule).
    let folder = dir.path().join("folder");
    std::fs::create_dir_all(&folder).unwrap();
    let mut list = String::from("# one path per line\n");
    let mut stream = Vec::new();
    for f in &seq.frames {
        let name = f.color.file_name().unwrap();
        std::fs::copy(&f.color, folder.join(name)).unwrap();
        let depth = f.depth.as_ref().unwrap();
        std::fs::copy(depth, folder.join(depth.file_name().unwrap())).unwrap();
        list += &format!("{}\n", f.color.display());
        stream.extend(std::fs::read(&f.color).unwrap());
    }
    let by_folder = dir.path().join("by-folder");
    let out = predict(&run, s(&folder), &by_folder, &["--lag", "3", "--fps", "10"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&by_folder.join("poses.txt")), reference, "folder");
    let stamps: Vec<f64> = records(&by_folder)
        .iter()
        .map(|r| r["timestamp"].as_f64().unwrap())
        .collect();
    assert_eq!(stamps[..3], [0.0, 0.1, 0.2], "--fps sets the timestamps");

    let list_file = dir.path().join("frames.txt");
    std::fs::write(&list_file, list).unwrap();
    let by_list = dir.path().join("by-list");
    let out = predict(&run, s(&list_file), &by_list, &["--lag", "3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&by_list.join("poses.txt")), reference, "list file");

    // Standard input: the PNG files back to back; records on stdout, one per frame.
    let by_stdin = dir.path().join("by-stdin");
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(["predict", "--run", s(&run), "--input", "-", "--out", s(&by_stdin)])
        .args(["--lag", "3", "--format", "jsonl"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&stream).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&by_stdin.join("poses.txt")), reference, "stdin");
    let lines: Vec<serde_json::Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), n, "a record per frame on stdout");
    assert_eq!(
        lines,
        records(&by_stdin),
        "stdout carries the lines of frames.jsonl"
    );
    assert_eq!(lines[4]["frame"], 4);
    assert_eq!(lines[4]["uncertainty"]["kind"], "none");
    assert!(lines[4]["pose"]["q_xyzw"].as_array().unwrap().len() == 4);

    // --score in the offline protocol gives vidloc eval's numbers for the sequence.
    let eval_dir = dir.path().join("eval");
    let out = vidloc(&[
        "eval",
        "--run",
        s(&run),
        "--data",
        s(&data),
        "--out",
        s(&eval_dir),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(eval_dir.join("metrics.json")).unwrap()).unwrap();
    let scored = dir.path().join("scored");
    let out = predict(&run, s(&seq_dir), &scored, &["--offline", "--score"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("median error"),
        "{}",
        text(&out.stderr)
    );
    let ours: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scored.join("metrics.json")).unwrap()).unwrap();
    // predict scores one method, under the column name `vidloc eval` gives the run.
    let scored_methods = ours["scenes"][seq.name.as_str()].as_object().unwrap();
    assert_eq!(scored_methods.len(), 1, "{scored_methods:?}");
    let method = scored_methods.keys().next().unwrap();
    assert!(method.starts_with("VidLoc ("), "{method}");
    let (a, b) = (
        &eval["scenes"]["room"][method.as_str()],
        &ours["scenes"][seq.name.as_str()][method.as_str()],
    );
    assert_eq!(a["frames"], b["frames"]);
    for key in [
        "median_translation_m",
        "answered_mean_translation_m",
        "median_rotation_deg",
        "answered_mean_rotation_deg",
    ] {
        let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
        assert!(
            (x - y).abs() <= 1e-6 * x.abs().max(1.0),
            "{key}: eval {x}, predict {y}"
        );
    }
    assert_eq!(a["pct_5cm_5deg"], b["pct_5cm_5deg"]);
    for file in [
        "score/errors.csv",
        "score/plots/top_seq-03.png",
        "score/plots/axes_seq-03.png",
    ] {
        assert!(scored.join(file).is_file(), "{file}");
    }
    let rec = records(&scored);
    assert!(rec[0]["error"]["translation_m"].as_f64().unwrap() >= 0.0);
}

#[test]
fn bad_inputs_are_one_line_naming_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_vidloc(dir.path());
    let out_dir = dir.path().join("out");
    // A folder without images.
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let line = error_line(&predict(&run, s(&empty), &out_dir, &[]));
    assert!(line.contains("no PNG or JPEG images"), "{line}");
    // --score without ground truth.
    let folder = dir.path().join("one");
    std::fs::create_dir_all(&folder).unwrap();
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let frame = dataset.frames(vidloc_data::Split::Test).next().unwrap();
    std::fs::copy(&frame.color, folder.join("a.png")).unwrap();
    let line = error_line(&predict(&run, s(&folder), &out_dir, &["--score"]));
    assert!(line.contains("--score needs"), "{line}");
    // A list naming a missing file, with its line.
    let list = dir.path().join("list.txt");
    std::fs::write(&list, format!("{}\nnope.png\n", frame.color.display())).unwrap();
    let line = error_line(&predict(&run, s(&list), &out_dir, &[]));
    assert!(line.contains("list.txt:2") && line.contains("nope.png"), "{line}");
    // Standard input that stops inside a PNG: the frame is named, no complete-looking log.
    let mut bytes = std::fs::read(&frame.color).unwrap();
    let whole = bytes.len();
    bytes.extend_from_within(..whole / 2);
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(["predict", "--run", s(&run), "--input", "-", "--out", s(&out_dir)])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(&bytes).unwrap();
    let out = child.wait_with_output().unwrap();
    let line = error_line(&out);
    assert!(
        line.contains("<stdin>: frame 1") && line.contains("truncated"),
        "{line}"
    );
    assert!(
        !out_dir.join("poses.txt").exists(),
        "no complete-looking pose log"
    );
    // Text on standard input.
    let mut child = Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(["predict", "--run", s(&run), "--input", "-", "--out", s(&out_dir)])
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"hello\n").unwrap();
    let line = error_line(&child.wait_with_output().unwrap());
    assert!(line.contains("neither a PNG nor a JPEG"), "{line}");
}

#[test]
fn an_h264_mp4_gives_the_poses_of_its_decoded_frames() {
    // The test encodes the frames itself. H.264 is lossy, so the poses are compared with those
    // of the same video decoded to PNG files (bit-identical), not with the original frames.
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_vidloc(dir.path());
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    let originals: Vec<_> = seq
        .frames
        .iter()
        .map(|f| vidloc_data::image::load_rgb(&f.color).unwrap())
        .collect();
    let video = dir.path().join("walk.mp4");
    vidloc_frames::video::write_mp4(&video, &originals, 10.0).unwrap();
    let by_video = dir.path().join("by-video");
    let out = predict(&run, s(&video), &by_video, &["--lag", "2"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let from_video = poses(&by_video.join("poses.txt"));
    assert_eq!(from_video.len(), originals.len(), "a pose per frame of the video");
    let stamps: Vec<f64> = records(&by_video)
        .iter()
        .map(|r| r["timestamp"].as_f64().unwrap())
        .collect();
    assert!(
        (stamps[5] - 0.5).abs() < 1e-9,
        "container timestamps at 10 fps: {}",
        stamps[5]
    );

    let decoded = dir.path().join("decoded");
    std::fs::create_dir_all(&decoded).unwrap();
    let source = vidloc_frames::open(&video, &Default::default()).unwrap();
    for frame in source {
        let frame = frame.unwrap();
        let rgb = frame.rgb.unwrap();
        image::RgbImage::from_raw(rgb.width, rgb.height, rgb.data)
            .unwrap()
            .save(decoded.join(format!("{:04}.png", frame.index)))
            .unwrap();
    }
    let by_frames = dir.path().join("by-decoded");
    let out = predict(&run, s(&decoded), &by_frames, &["--lag", "2"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&by_frames.join("poses.txt")), from_video);
}

#[test]
fn forest_predicts_rgbd_frames_and_scores_as_forest_eval() {
    let dir = tempfile::tempdir().unwrap();
    let data = common::tiny_room(dir.path(), 7);
    let model = common::tiny_forest(dir.path(), &data);
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    assert_eq!(dataset.sequences(vidloc_data::Split::Test).count(), 1);
    let seq_dir = data.join(&seq.name);
    // A weak forest (40x30 frames): some frames pass the inlier test, some do not.
    const LOCALIZE: [&str; 4] = ["--pixels", "400", "--min-inlier-fraction", "0.05"];
    let forest_predict = |input: &Path, out: &Path, extra: &[&str]| {
        let mut args = vec![
            "predict",
            "--model",
            s(&model),
            "--input",
            s(input),
            "--out",
            s(out),
        ];
        args.extend_from_slice(&LOCALIZE);
        args.extend_from_slice(extra);
        vidloc(&args)
    };

    // --score on the test sequence gives `vidloc forest eval`'s numbers (same draws per frame).
    let eval_dir = dir.path().join("eval");
    let out = vidloc(&[
        "forest",
        "eval",
        "--model",
        s(&model),
        "--data",
        s(&data),
        "--out",
        s(&eval_dir),
        LOCALIZE[0],
        LOCALIZE[1],
        LOCALIZE[2],
        LOCALIZE[3],
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let eval: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(eval_dir.join("metrics.json")).unwrap()).unwrap();
    let scored = dir.path().join("scored");
    let out = forest_predict(&seq_dir, &scored, &["--score"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let ours: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scored.join("metrics.json")).unwrap()).unwrap();
    let (a, b) = (
        &eval["scenes"]["room"]["SCoRe Forest"],
        &ours["scenes"][seq.name.as_str()]["SCoRe Forest"],
    );
    for key in [
        "frames",
        "frames_without_estimate",
        "median_translation_m",
        "median_rotation_deg",
        "answered_mean_translation_m",
        "pct_5cm_5deg",
    ] {
        assert_eq!(a[key], b[key], "{key}: forest eval {a}, predict {b}");
    }

    // Per frame: the inliers, or a null pose with the reason; a TUM line only with a pose.
    let rec = records(&scored);
    assert_eq!(rec.len(), seq.frames.len());
    let estimated = rec.iter().filter(|r| !r["pose"].is_null()).count();
    assert_eq!(
        estimated as u64,
        b["frames"].as_u64().unwrap() - b["frames_without_estimate"].as_u64().unwrap()
    );
    assert!(
        estimated > 0 && estimated < rec.len(),
        "frames with and without an estimate: {estimated} of {}",
        rec.len()
    );
    for r in &rec {
        match r["uncertainty"]["kind"].as_str().unwrap() {
            "forest" => assert!(r["uncertainty"]["inliers"].as_u64().unwrap() > 0, "{r}"),
            "no_estimate" => {
                assert!(r["pose"].is_null() && r["error"].is_null(), "{r}");
                assert!(!r["uncertainty"]["reason"].as_str().unwrap().is_empty());
            }
            other => panic!("unexpected uncertainty {other}: {r}"),
        }
    }
    let logged = poses(&scored.join("poses.txt"));
    assert_eq!(
        logged.len(),
        estimated,
        "poses.txt holds the estimated frames only"
    );

    // A folder of the same colour + depth files (paired by name) gives the same poses; without
    // --score the trajectory figures are drawn from the estimates alone.
    let folder = dir.path().join("folder");
    std::fs::create_dir_all(&folder).unwrap();
    for f in &seq.frames {
        for p in [&f.color, f.depth.as_ref().unwrap()] {
            std::fs::copy(p, folder.join(p.file_name().unwrap())).unwrap();
        }
    }
    let by_folder = dir.path().join("by-folder");
    let scale = dataset.depth_units_per_metre().to_string();
    let out = forest_predict(&folder, &by_folder, &["--depth-scale", &scale]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&by_folder.join("poses.txt")), logged, "folder");
    for file in ["plots/top.png", "plots/axes.png"] {
        assert!(by_folder.join(file).is_file(), "{file}");
    }

    // With --temporal, offline and with a lag of 3, predict scores as `forest eval --temporal`
    // does (same draws, same tracking, same motion prior from the training walks: given with
    // --motion-from offline, the one the model recorded at training with the lag).
    for (name, lag) in [("offline", None), ("lag3", Some("3"))] {
        let eval_dir = dir.path().join(format!("eval-{name}"));
        let mut args = vec![
            "forest",
            "eval",
            "--model",
            s(&model),
            "--data",
            s(&data),
            "--out",
            s(&eval_dir),
            "--temporal",
        ];
        args.extend_from_slice(&LOCALIZE);
        let mut extra = vec!["--score", "--temporal"];
        match lag {
            Some(l) => {
                args.extend_from_slice(&["--lag", l]);
                extra.extend_from_slice(&["--lag", l]);
            }
            None => extra.extend_from_slice(&["--offline", "--motion-from", s(&data)]),
        }
        let out = vidloc(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let eval: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(eval_dir.join("metrics.json")).unwrap()).unwrap();
        let predicted = dir.path().join(format!("predict-{name}"));
        let out = forest_predict(&seq_dir, &predicted, &extra);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let ours: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(predicted.join("metrics.json")).unwrap()).unwrap();
        let (a, b) = (
            &eval["scenes"]["room"]["SCoRe Forest + temporal"],
            &ours["scenes"][seq.name.as_str()]["SCoRe Forest + temporal"],
        );
        for key in [
            "frames",
            "frames_without_estimate",
            "median_translation_m",
            "pct_5cm_5deg",
        ] {
            assert_eq!(a[key], b[key], "{name} {key}: forest eval {a}, predict {b}");
        }
        for r in records(&predicted) {
            let kind = r["uncertainty"]["kind"].as_str().unwrap().to_string();
            assert!(kind == "forest_temporal" || kind == "no_estimate", "{r}");
        }
    }
    // --lag without --temporal is refused for a forest.
    let line = error_line(&forest_predict(&seq_dir, &dir.path().join("y"), &["--lag", "2"]));
    assert!(line.contains("--temporal"), "{line}");

    // Colour without depth is refused, naming the frame.
    let colour_only = dir.path().join("colour-only");
    std::fs::create_dir_all(&colour_only).unwrap();
    let first = &seq.frames[0].color;
    std::fs::copy(first, colour_only.join(first.file_name().unwrap())).unwrap();
    let line = error_line(&forest_predict(&colour_only, &dir.path().join("x"), &[]));
    assert!(
        line.contains("no depth image") || line.contains("RGB-D"),
        "{line}"
    );
}

#[test]
fn hostile_videos_single_images_and_a_failed_run_over_an_old_output() {
    let dir = tempfile::tempdir().unwrap();
    let (run, data) = tiny_vidloc(dir.path());
    let dataset = vidloc_data::Dataset::open(&data).unwrap();
    let seq = dataset.sequences(vidloc_data::Split::Test).next().unwrap();
    let out_dir = dir.path().join("out");

    // The two MP4s of issue #23 (empty and overflowing stts): exit 2, one line, no panic.
    let originals: Vec<_> = seq.frames[..4]
        .iter()
        .map(|f| vidloc_data::image::load_rgb(&f.color).unwrap())
        .collect();
    let video = dir.path().join("walk.mp4");
    vidloc_frames::video::write_mp4(&video, &originals, 10.0).unwrap();
    let valid = std::fs::read(&video).unwrap();
    let boxes = |f: fn(&[u8]) -> Option<Vec<u8>>| f(&valid).unwrap();
    for (name, bytes) in [
        ("empty-stts.mp4", boxes(vidloc_frames::video::boxes::empty_stts)),
        (
            "overflowing-stts.mp4",
            boxes(vidloc_frames::video::boxes::overflowing_stts),
        ),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let line = error_line(&predict(&run, s(&path), &out_dir, &[]));
        assert!(line.contains(name) && line.contains("stts"), "{line}");
    }

    // One PNG as --input: one frame, one pose.
    let single = dir.path().join("single");
    let out = predict(&run, s(&seq.frames[0].color), &single, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(poses(&single.join("poses.txt")).len(), 1);

    // A frame of another size: the error names its file. Run into the output of the single
    // image: the old complete log does not stay beside the new partial one.
    let mixed = dir.path().join("mixed");
    std::fs::create_dir_all(&mixed).unwrap();
    std::fs::copy(&seq.frames[0].color, mixed.join("a.png")).unwrap();
    std::fs::copy(&seq.frames[1].color, mixed.join("b.png")).unwrap();
    image::RgbImage::new(20, 16).save(mixed.join("c.png")).unwrap();
    let line = error_line(&predict(&run, s(&mixed), &single, &[]));
    assert!(
        line.contains("c.png") && line.contains("20x16 but the stream started with 40x30"),
        "{line}"
    );
    assert!(!single.join("poses.txt").exists(), "the old complete log is gone");
    assert!(!single.join("frames.jsonl").exists());
    assert!(
        single.join("poses.txt.partial").exists(),
        "the failed run's partial log"
    );

    // The decoding limit: an image over --max-pixels is refused naming it, its size and the limit.
    let line = error_line(&predict(
        &run,
        s(&seq.frames[0].color),
        &out_dir,
        &["--max-pixels", "1000"],
    ));
    assert!(
        line.contains("40x30 pixels") && line.contains("decoding limit") && line.contains("(1000 pixels)"),
        "{line}"
    );
}
