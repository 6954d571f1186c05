//! `vidloc bench`: the reference workloads (in `vidloc_nn::bench`, beside the kernels they
//! time), the PyTorch side run in the same go ([`peer`]) and the comparison of the two
//! ([`compare`]).

mod compare;
pub mod peer;

pub use compare::{Comparison, Event, compare};
pub use vidloc_nn::bench::{BenchResult, BenchSettings, WorkloadGroup};

use std::path::{Path, PathBuf};

use peer::python_has_torch;

use crate::AppError;

/// The interpreter bench.py runs with, or why the peer side is skipped.
pub enum Peer {
    /// Run `bench.py` with this interpreter.
    Python(PathBuf),
    /// Skipped, with the reason (a note for the user), or `None` when asked to skip.
    Skipped(Option<String>),
}

/// Chooses the peer interpreter: `python` when given (an error if it cannot import torch or the
/// script is missing), else `python3` if it can import torch (a note otherwise).
pub fn peer_python(python: Option<&Path>, peer_bench: &Path, no_peer: bool) -> Result<Peer, AppError> {
    if no_peer {
        return Ok(Peer::Skipped(None));
    }
    let script = peer_bench.join("bench.py");
    let missing = || {
        format!(
            "{}: peer benchmark not found (set --peer-bench DIR)",
            script.display()
        )
    };
    match python {
        Some(python) => {
            if !python_has_torch(python) {
                return Err(AppError::Invalid(format!(
                    "{}: cannot import torch (needed by --python)",
                    python.display()
                )));
            }
            if !script.is_file() {
                return Err(AppError::Invalid(missing()));
            }
            Ok(Peer::Python(python.to_path_buf()))
        }
        None => {
            let python = PathBuf::from("python3");
            Ok(if !python_has_torch(&python) {
                Peer::Skipped(Some(
                    "peer benchmark skipped: python3 cannot import torch (use --python PATH)".into(),
                ))
            } else if !script.is_file() {
                Peer::Skipped(Some(missing()))
            } else {
                Peer::Python(python)
            })
        }
    }
}

/// `fw` of our results on a GPU (bench.py's schema; Flex results keep the timing module's).
const FRAMEWORK_WGPU: &str = "vidloc-burn-wgpu";

/// One of our results as a JSON line: bench.py's fields plus the device it ran on.
pub fn ours_json_line(result: &BenchResult, device: &crate::device::SelectedDevice) -> String {
    let mut result = result.clone();
    if device.is_gpu() {
        result.fw = FRAMEWORK_WGPU.to_string();
    }
    let mut value = serde_json::to_value(&result).unwrap_or_default();
    value["device"] = device.description.clone().into();
    value.to_string()
}

/// One of bench.py's results as a JSON line.
pub fn peer_json_line(result: &BenchResult) -> String {
    serde_json::to_value(result).unwrap_or_default().to_string()
}

/// The side-by-side table (PyTorch and ours, medians and minima, ratios), one line per
/// workload under a header.
pub fn comparison_table(comparisons: &[Comparison], rounds: usize) -> String {
    let mut table = format!(
        "{:<28} {:>12} {:>12} {:>9} {:>12} {:>12} {:>9}{}\n",
        "workload",
        "pytorch med",
        "vidloc med",
        "ratio med",
        "pytorch min",
        "vidloc min",
        "ratio min",
        if rounds > 1 { "  (medians over rounds)" } else { "" }
    );
    for c in comparisons {
        table += &format!(
            "{:<28} {:>12.2} {:>12.2} {:>9.2} {:>12.2} {:>12.2} {:>9.2}\n",
            c.workload,
            c.pytorch_med_ms,
            c.ours_med_ms,
            c.ratio_med,
            c.pytorch_min_ms,
            c.ours_min_ms,
            c.ratio_min
        );
    }
    table
}

/// A comparison as a JSON line (ratios rounded to 3 decimals, the per-round ratios included).
pub fn comparison_json_line(c: &Comparison, rounds: usize, device: &str) -> String {
    let round3 = |x: f64| (x * 1000.0).round() / 1000.0;
    serde_json::json!({
        "wl": c.workload,
        "rounds": rounds,
        "pytorch_med_ms": c.pytorch_med_ms,
        "ours_med_ms": c.ours_med_ms,
        "ratio_pytorch_over_ours": round3(c.ratio_med),
        "ratios_per_round": c.ratios_per_round.iter().map(|&x| round3(x)).collect::<Vec<_>>(),
        "pytorch_min_ms": c.pytorch_min_ms,
        "ours_min_ms": c.ours_min_ms,
        "ratio_min_pytorch_over_ours": round3(c.ratio_min),
        "device": device,
    })
    .to_string()
}
