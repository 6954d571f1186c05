//! Timing one workload exactly as bench.py's `bench()` does: `warm` untimed calls, then `reps`
//! timed calls; min and median (mean of the middle two for an even count) in milliseconds.

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// One JSON line of the benchmark (bench.py's schema; `fw` names the framework).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BenchResult {
    pub fw: String,
    pub wl: String,
    pub batch: usize,
    pub min_ms: f64,
    pub med_ms: f64,
    pub thr_per_s: f64,
}

/// This crate's `fw` value.
pub const FRAMEWORK: &str = "vidloc-burn-flex";

/// The median of an ascending `sorted` slice (mean of the middle two for an even count).
pub fn median(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    }
}

fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// Times `run` (which must finish its work before returning, e.g. by reading its output back).
///
/// # Panics
/// If `reps` is 0.
pub fn time_workload(
    name: &str,
    batch: usize,
    reps: usize,
    warm: usize,
    mut run: impl FnMut(),
) -> BenchResult {
    assert!(reps > 0, "at least one timed repetition");
    for _ in 0..warm {
        run();
    }
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let start = Instant::now();
            run();
            start.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    let med = median(&times);
    BenchResult {
        fw: FRAMEWORK.to_string(),
        wl: name.to_string(),
        batch,
        min_ms: round2(times[0]),
        med_ms: round2(med),
        thr_per_s: round2(batch as f64 * 1e3 / med),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_matches_python_statistics_median() {
        assert_eq!(median(&[1.0, 2.0, 10.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 4.0, 10.0]), 3.0);
    }
}
