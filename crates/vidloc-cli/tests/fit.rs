//! `vidloc fit` end to end on a tiny synthetic room (RGB-D, so all three recipes run), with the
//! shipped recipes cut to one epoch: the runs, the evaluation and the summary are written, the
//! table is printed, a second call keeps the finished runs, and data without a test split is one
//! error line. Needs the EfficientNet-Lite0 weights (`scripts/fetch-weights.sh`, which CI runs);
//! skipped with a printed reason when they are absent, as the other pretrained-weights tests are.

mod common;

use common::{error_line, s, text, tiny_room};

const SHORT: [&str; 4] = ["--set", "train.min_steps=0", "--set", "train.epochs=1"];

/// The checkout's weights directory (what `scripts/fetch-weights.sh` fills).
const WEIGHTS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../.weights");

/// `vidloc fit` with the checkout's `.weights/` (what `scripts/fetch-weights.sh` fills) as
/// `$VIDLOC_WEIGHTS`, so the test does not depend on the user cache.
fn fit(data: &std::path::Path, out: &std::path::Path) -> std::process::Output {
    let mut args = vec!["fit", "--data", s(data), "--out", s(out), "--quiet"];
    args.extend_from_slice(&SHORT);
    std::process::Command::new(env!("CARGO_BIN_EXE_vidloc"))
        .args(&args)
        .env("VIDLOC_WEIGHTS", WEIGHTS_DIR)
        .output()
        .unwrap()
}

#[test]
fn fit_trains_evaluates_and_continues() {
    let weights = std::path::Path::new(WEIGHTS_DIR).join("efficientnet-lite0-57934424.pth");
    if !weights.is_file() {
        eprintln!(
            "skipped: {} is absent (run scripts/fetch-weights.sh)",
            weights.display()
        );
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 2);
    let out = tmp.path().join("fit");
    let result = fit(&data, &out);
    assert!(result.status.success(), "{}", text(&result.stderr));
    let table = text(&result.stdout);
    for method in [
        "Mean pose",
        "PoseNet (RGB)",
        "Smoothing baseline (RGB)",
        "VidLoc (RGB)",
        "VidLoc (RGB-D)",
    ] {
        assert!(table.contains(method), "{method} missing from {table}");
    }
    for run in ["posenet", "vidloc", "vidloc-rgbd"] {
        for file in ["config.toml", "metrics.jsonl", "curves.png", "train.log"] {
            assert!(out.join(run).join(file).is_file(), "{run}/{file}");
        }
    }
    for file in ["fit.md", "fit.json", "eval/metrics.json", "eval/table.md"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("fit.json")).unwrap()).unwrap();
    assert_eq!(summary["runs"].as_array().unwrap().len(), 3);
    // The recipes' weights were found through the search path and recorded absolute.
    let config = std::fs::read_to_string(out.join("vidloc/config.toml")).unwrap();
    let weights: toml::Table = toml::from_str(&config).unwrap();
    assert!(
        std::path::Path::new(weights["model"]["weights"].as_str().unwrap()).is_absolute(),
        "{config}"
    );

    // Again: the finished runs are kept (resumed with nothing left to do), the table is the same.
    let metrics = std::fs::read_to_string(out.join("posenet/metrics.jsonl")).unwrap();
    let again = fit(&data, &out);
    assert!(again.status.success(), "{}", text(&again.stderr));
    assert_eq!(
        std::fs::read_to_string(out.join("posenet/metrics.jsonl")).unwrap(),
        metrics
    );
    assert_eq!(text(&again.stdout).lines().next(), table.lines().next());
}

#[test]
fn fit_without_a_test_split_is_one_error_line() {
    let tmp = tempfile::tempdir().unwrap();
    let data = tiny_room(tmp.path(), 2);
    std::fs::write(data.join("TestSplit.txt"), "").unwrap();
    let line = error_line(&fit(&data, &tmp.path().join("fit")));
    assert!(
        line.contains("no test split") && line.contains("split.txt"),
        "{line}"
    );
}
