//! The files a prediction run writes into its output directory, and removing an older run's
//! outputs from it before a new run writes there.
//!
//! Why: the logs grow under `.partial` names and are renamed when the source ends
//! ([`crate::GrowingFile`]), so a run that fails midway leaves only `.partial` files — but an
//! older complete `poses.txt` in the same `--out` would stay beside them and look like this run's
//! result. The directory itself is not replaced (readers follow `poses.txt.partial` in it while
//! the stream runs); only the names this crate writes are removed, nothing else in `--out`.

use std::path::Path;

use crate::PredictError;

/// The TUM pose log, one line per estimated frame.
pub const POSES_FILE: &str = "poses.txt";
/// The per-frame records, JSON lines.
pub const FRAMES_FILE: &str = "frames.jsonl";
/// With `--score`: the metrics of the sequence, as `vidloc eval` writes them.
pub const METRICS_FILE: &str = "metrics.json";
/// With `--score`: `vidloc eval`'s per-scene outputs (pose logs, errors.csv, plots).
pub const SCORE_DIR: &str = "score";
/// Without `--score`: the estimated trajectory from above.
pub const TOP_VIEW_PLOT: &str = "plots/top.png";
/// Without `--score`: x, y, z, roll, pitch, yaw of the estimates against time.
pub const AXES_PLOT: &str = "plots/axes.png";

/// Removes every output of an earlier `predict` into `out` (complete or `.partial`).
pub(crate) fn remove_old_outputs(out: &Path) -> Result<(), PredictError> {
    for name in [POSES_FILE, FRAMES_FILE, METRICS_FILE, TOP_VIEW_PLOT, AXES_PLOT] {
        for file in [out.join(name), out.join(format!("{name}.partial"))] {
            match std::fs::remove_file(&file) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    return Err(PredictError::io(&file, e));
                }
                _ => {}
            }
        }
    }
    let score = out.join(SCORE_DIR);
    match std::fs::remove_dir_all(&score) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(PredictError::io(&score, e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_outputs_go() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path();
        std::fs::create_dir_all(out.join("plots")).unwrap();
        std::fs::create_dir_all(out.join(SCORE_DIR).join("room")).unwrap();
        for name in [
            POSES_FILE,
            "frames.jsonl.partial",
            METRICS_FILE,
            TOP_VIEW_PLOT,
            "notes.txt",
        ] {
            std::fs::write(out.join(name), "old").unwrap();
        }
        remove_old_outputs(out).unwrap();
        let mut left: Vec<String> = walk(out);
        left.sort();
        assert_eq!(left, ["notes.txt", "plots"]);
        remove_old_outputs(out).unwrap();
    }

    fn walk(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect()
    }
}
