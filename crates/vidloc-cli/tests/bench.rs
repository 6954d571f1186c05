//! `vidloc bench`: JSON lines with bench.py's workload names, and clear errors for a bad
//! `--python` / `--peer-bench`.

use std::process::Command;

fn vidloc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vidloc"))
}

#[test]
fn small_workloads_print_one_json_line_each_with_bench_py_names() {
    let out = vidloc()
        .args(["bench", "--workload", "small", "--reps", "1", "--no-peer"])
        .output()
        .expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("JSON line"))
        .collect();
    let names: Vec<&str> = lines.iter().map(|l| l["wl"].as_str().expect("wl")).collect();
    assert_eq!(
        names,
        ["smallcnn_fwd_b32", "smallcnn_fwd_b1", "smallcnn_train_b32"]
    );
    for line in &lines {
        assert_eq!(line["fw"], "vidloc-burn-flex");
        let (min, med) = (
            line["min_ms"].as_f64().expect("min"),
            line["med_ms"].as_f64().expect("med"),
        );
        assert!(min > 0.0 && med >= min, "{line}");
    }
}

#[test]
fn a_python_without_torch_is_a_one_line_error_naming_it() {
    let out = vidloc()
        .args(["bench", "--workload", "small", "--python", "/nonexistent/python3"])
        .output()
        .expect("run");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.trim(),
        "error: /nonexistent/python3: cannot import torch (needed by --python)"
    );
    assert!(out.stdout.is_empty(), "nothing timed before the error");
}
