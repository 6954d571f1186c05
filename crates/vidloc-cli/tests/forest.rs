//! `vidloc forest train|eval`: end to end on the synthetic distinctive room, and clear one-line
//! errors on bad input.

mod common;

use common::{error_line, fixture, s, text, vidloc};
use std::path::Path;

use vidloc_synth::{Preset, SynthOptions, render_scene};

#[test]
fn trains_and_relocalizes_the_synthetic_room() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tmp.path().join("room");
    // Four sequences of 200 frames: three for training, the last for testing.
    let opts = SynthOptions {
        seed: 3,
        sequences: 4,
        frames: 200,
        width: 160,
        height: 120,
        ..SynthOptions::default()
    };
    render_scene(Preset::Room, &opts, &data, &|| {}).unwrap();
    let model = tmp.path().join("models/room.forest");
    let out = vidloc(&[
        "forest",
        "train",
        "--data",
        s(&data),
        "--output",
        s(&model),
        "--trees",
        "3",
        "--depth",
        "14",
        "--frames-per-tree",
        "150",
        "--pixels-per-frame",
        "800",
        "--features-per-node",
        "48",
        "--min-samples-leaf",
        "4",
        "--seed",
        "1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("trained 3 trees"),
        "{}",
        text(&out.stdout)
    );

    let eval_dir = tmp.path().join("eval");
    let out = vidloc(&[
        "forest",
        "eval",
        "--model",
        s(&model),
        "--data",
        s(&data),
        "--out",
        s(&eval_dir),
        "--pixels",
        "1500",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    println!("{}", text(&out.stdout));

    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(eval_dir.join("metrics.json")).unwrap()).unwrap();
    let m = &metrics["scenes"]["room"]["SCoRe Forest"];
    let num = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("{k} in {m}"));
    assert_eq!(num("frames"), 200.0);
    assert!(num("median_translation_m") <= 0.05, "{m}");
    assert!(num("median_rotation_deg") <= 2.0, "{m}");
    // Part of the test walk sees a wall from angles no training walk did; the forest gives no
    // pose there (27.5 % of frames with this seed) rather than a wrong one.
    assert!(num("fraction_without_estimate") <= 0.4, "{m}");
    assert!(num("pct_5cm_5deg") >= 55.0, "{m}");
    assert!(
        num("train_seconds") > 0.0 && num("test_ms_per_frame_median") > 0.0,
        "{m}"
    );

    // Pose log: one line per estimated frame, TUM order, unit quaternion.
    let log = std::fs::read_to_string(eval_dir.join("poses/score-forest/seq-04.txt")).unwrap();
    let rows: Vec<Vec<f64>> = log
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    let estimated = 200 - num("frames_without_estimate") as usize;
    assert_eq!(rows.len(), estimated);
    for r in &rows {
        assert_eq!(r.len(), 8);
        let n = (r[4] * r[4] + r[5] * r[5] + r[6] * r[6] + r[7] * r[7]).sqrt();
        assert!((n - 1.0).abs() < 1e-6);
    }
    // Error CSV: a header and one row per test frame.
    let csv = std::fs::read_to_string(eval_dir.join("errors.csv")).unwrap();
    assert!(csv.starts_with("method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate\n"));
    assert_eq!(csv.lines().count(), 201);

    // The temporal forest, offline and streaming without lag: the same frames, the new method's
    // name, its own counts, and on this unambiguous room no worse than the plain forest.
    for (name, extra) in [("temporal", &[][..]), ("lag0", &["--lag", "0"][..])] {
        let dir = tmp.path().join(name);
        let mut args = vec![
            "forest",
            "eval",
            "--model",
            s(&model),
            "--data",
            s(&data),
            "--out",
            s(&dir),
            "--pixels",
            "1500",
            "--temporal",
        ];
        args.extend_from_slice(extra);
        let out = vidloc(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        assert!(text(&out.stdout).contains("temporal ("), "{}", text(&out.stdout));
        let metrics: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("metrics.json")).unwrap()).unwrap();
        let t = &metrics["scenes"]["room"]["SCoRe Forest + temporal"];
        let tnum = |k: &str| t[k].as_f64().unwrap_or_else(|| panic!("{k} in {t}"));
        assert_eq!(tnum("frames"), 200.0);
        assert!(tnum("pct_5cm_5deg") >= num("pct_5cm_5deg") - 5.0, "{t} vs {m}");
        assert!(
            tnum("median_translation_m") <= num("median_translation_m") + 0.01,
            "{t} vs {m}"
        );
        assert_eq!(
            t["temporal"]["config"]["lag"].as_u64(),
            extra.get(1).map(|l| l.parse().unwrap())
        );
        assert!(
            t["temporal"]["motion_prior"]["translation_m"].as_f64().unwrap() > 0.0,
            "{t}"
        );
        let frames = std::fs::read_to_string(dir.join("forest_frames.csv")).unwrap();
        assert!(frames.starts_with("sequence,frame,has_estimate,source,hypothesis,hypotheses,"));
        assert_eq!(frames.lines().count(), 201);
        assert!(dir.join("poses/score-forest-temporal/seq-04.txt").exists());
        let hyps = std::fs::read_to_string(dir.join("forest_hypotheses.csv")).unwrap();
        assert!(hyps.starts_with("sequence,frame,hypothesis,kind,chosen,inliers,"));
        let chosen = hyps
            .lines()
            .filter(|l| l.split(',').nth(4) == Some("true"))
            .count();
        let chosen_in_frames = frames
            .lines()
            .filter(|l| l.split(',').nth(3) == Some("chosen"))
            .count();
        assert_eq!(chosen, chosen_in_frames, "one chosen hypothesis per chosen frame");
    }
}

#[test]
fn bad_model_files_are_one_line_errors_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let out_dir = tmp.path().join("out");
    let fixture = fixture();
    let eval = |model: &Path| {
        vidloc(&[
            "forest",
            "eval",
            "--model",
            s(model),
            "--data",
            s(&fixture),
            "--out",
            s(&out_dir),
        ])
    };

    let garbage = tmp.path().join("garbage.forest");
    std::fs::write(&garbage, b"PNG not a model at all").unwrap();
    let line = error_line(&eval(&garbage));
    assert!(
        line.contains("garbage.forest") && line.contains("wrong magic"),
        "{line}"
    );

    // A real model, cut short.
    let model = tmp.path().join("real.forest");
    let out = vidloc(&[
        "forest",
        "train",
        "--data",
        s(&fixture),
        "--output",
        s(&model),
        "--trees",
        "1",
        "--depth",
        "4",
        "--frames-per-tree",
        "2",
        "--pixels-per-frame",
        "200",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let bytes = std::fs::read(&model).unwrap();
    let cut = tmp.path().join("cut.forest");
    std::fs::write(&cut, &bytes[..bytes.len() - 3]).unwrap();
    let line = error_line(&eval(&cut));
    assert!(
        line.contains("cut.forest") && line.contains("checksum mismatch"),
        "{line}"
    );
    // A byte flipped in the trees.
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x04;
    std::fs::write(&cut, &flipped).unwrap();
    let line = error_line(&eval(&cut));
    assert!(
        line.contains("cut.forest") && line.contains("checksum mismatch"),
        "{line}"
    );

    let line = error_line(&eval(&tmp.path().join("absent.forest")));
    assert!(line.contains("absent.forest"), "{line}");
    assert!(!out_dir.exists(), "nothing written on failure");
}

#[test]
fn bad_datasets_and_arguments_are_one_line_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no-such-scene");
    let line = error_line(&vidloc(&[
        "forest",
        "train",
        "--data",
        s(&missing),
        "--output",
        s(&tmp.path().join("m")),
    ]));
    assert!(line.contains("no-such-scene"), "{line}");

    let line = error_line(&vidloc(&[
        "forest",
        "train",
        "--data",
        s(&fixture()),
        "--output",
        s(&tmp.path().join("m")),
        "--trees",
        "0",
    ]));
    assert!(line.contains("trees"), "{line}");
    assert!(!tmp.path().join("m").exists());
}
