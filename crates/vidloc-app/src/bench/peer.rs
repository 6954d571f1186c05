//! Running the PyTorch side (`peer-bench/bench.py`) in the same session, so that ratios compare
//! numbers measured on the same machine under the same load.

use std::path::{Path, PathBuf};
use std::process::Command;

use thiserror::Error;

use vidloc_nn::bench::{BenchResult, BenchSettings, WorkloadGroup};

#[derive(Debug, Error)]
pub enum PeerBenchError {
    #[error("{path}: cannot run the peer benchmark: {message}", path = path.display())]
    Spawn { path: PathBuf, message: String },
    #[error("{path}: the peer benchmark failed ({status}): {stderr}", path = path.display())]
    Failed {
        path: PathBuf,
        status: String,
        stderr: String,
    },
    #[error("{path}: line {line} of the peer benchmark's output is not a result: {message}", path = path.display())]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },
}

/// Whether `python` can import torch (the peer benchmark's only requirement).
pub fn python_has_torch(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import torch"])
        .output()
        .map(|out| out.status.success())
        .unwrap_or(false)
}

/// Runs `bench.py` from `peer_dir` with `python` for `groups` (with `REPS` = `settings.reps`) and
/// returns its workload lines (the final memory line is skipped).
pub fn run_peer_bench(
    python: &Path,
    peer_dir: &Path,
    groups: &[WorkloadGroup],
    settings: &BenchSettings,
) -> Result<Vec<BenchResult>, PeerBenchError> {
    let script = peer_dir.join("bench.py");
    let output = Command::new(python)
        .arg(&script)
        .args(groups.iter().map(|g| g.as_str()))
        .env("REPS", settings.reps.to_string())
        .output()
        .map_err(|e| PeerBenchError::Spawn {
            path: script.clone(),
            message: e.to_string(),
        })?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr
            .lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("")
            .to_string();
        return Err(PeerBenchError::Failed {
            path: script,
            status: output.status.to_string(),
            stderr: last,
        });
    }
    parse_peer_output(&script, &String::from_utf8_lossy(&output.stdout))
}

/// Parses bench.py's stdout: one JSON object per line; lines without `wl` (the memory summary)
/// are skipped.
pub fn parse_peer_output(script: &Path, stdout: &str) -> Result<Vec<BenchResult>, PeerBenchError> {
    let mut results = Vec::new();
    for (i, line) in stdout.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let parse_error = |message: String| PeerBenchError::Parse {
            path: script.to_path_buf(),
            line: i + 1,
            message,
        };
        let value: serde_json::Value = serde_json::from_str(line).map_err(|e| parse_error(e.to_string()))?;
        if value.get("wl").is_none() {
            continue;
        }
        results.push(serde_json::from_value(value).map_err(|e| parse_error(e.to_string()))?);
    }
    Ok(results)
}

/// PyTorch / ours for the workload of the same name (> 1: we are faster), as
/// `(median ratio, min ratio)`; the min ratio is the steadier one on a loaded machine.
pub fn speed_ratio(ours: &BenchResult, peer: &[BenchResult]) -> Option<(f64, f64)> {
    peer.iter()
        .find(|p| p.wl == ours.wl)
        .map(|p| (p.med_ms / ours.med_ms, p.min_ms / ours.min_ms))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_bench_py_lines_and_skips_the_memory_line() {
        let out = "{\"fw\": \"pytorch\", \"wl\": \"smallcnn_fwd_b32\", \"batch\": 32, \"min_ms\": 10.0, \
                   \"med_ms\": 12.5, \"thr_per_s\": 2560.0}\n{\"fw\": \"pytorch\", \"peak_rss_mb\": 900}\n";
        let parsed = parse_peer_output(Path::new("bench.py"), out).expect("parses");
        assert_eq!(parsed.len(), 1);
        assert_eq!(parsed[0].wl, "smallcnn_fwd_b32");
        let ours = BenchResult {
            fw: "x".into(),
            wl: "smallcnn_fwd_b32".into(),
            batch: 32,
            min_ms: 5.0,
            med_ms: 5.0,
            thr_per_s: 0.0,
        };
        assert_eq!(speed_ratio(&ours, &parsed), Some((2.5, 2.0)));
    }

    #[test]
    fn a_garbled_line_names_the_script_and_line() {
        let err = parse_peer_output(Path::new("peer/bench.py"), "{\"wl\": 1}\n").expect_err("bad line");
        assert!(err.to_string().starts_with("peer/bench.py: line 1 "), "{err}");
    }
}
