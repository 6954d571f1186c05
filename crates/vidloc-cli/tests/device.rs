//! `--device`: in a default build (no `gpu` feature) `gpu` is a one-line error telling how to
//! rebuild, `auto` says it fell back to the CPU, and bench's JSON lines name the device.
#![cfg(not(feature = "gpu"))]

mod common;

use common::vidloc;
use std::process::Output;

/// One quick LSTM benchmark repetition (no PyTorch side) on `device`.
fn bench_lstm_on(device: &str) -> Output {
    vidloc(&[
        "bench",
        "--workload",
        "lstm",
        "--reps",
        "1",
        "--no-peer",
        "--device",
        device,
    ])
}

#[test]
fn gpu_without_the_feature_is_a_one_line_error_saying_how_to_rebuild() {
    let out = bench_lstm_on("gpu");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim(),
        "error: vidloc was built without the `gpu` feature; rebuild with `--features vidloc-nn/gpu`"
    );
    assert!(out.stdout.is_empty(), "nothing timed before the error");
}

#[test]
fn auto_falls_back_to_flex_says_so_and_bench_lines_name_the_device() {
    let out = bench_lstm_on("auto");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("note: vidloc was built without the `gpu` feature; using the Flex CPU backend"),
        "{stderr}"
    );
    assert!(
        stderr.contains("device: flex (pure-Rust CPU backend)"),
        "{stderr}"
    );
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    assert_eq!(lines.len(), 8, "four BiLSTM shapes, forward and forward+backward");
    for line in &lines {
        assert_eq!(line["device"], "flex (pure-Rust CPU backend)", "{line}");
        assert_eq!(line["fw"], "vidloc-burn-flex", "{line}");
    }
}

#[test]
fn an_unknown_device_lists_the_choices() {
    let out = vidloc(&["train", "--device", "cuda"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("[possible values: cpu, gpu, auto]"), "{stderr}");
}

#[test]
fn eval_with_gpu_without_the_feature_fails_before_loading_anything() {
    let stairs = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample"
    );
    let out = vidloc(&[
        "eval",
        "--run",
        "no-such-run",
        "--data",
        stairs,
        "--device",
        "gpu",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim(),
        "error: vidloc was built without the `gpu` feature; rebuild with `--features vidloc-nn/gpu`"
    );
}
