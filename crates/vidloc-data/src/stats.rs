//! Translation statistics of the training split, used to normalise regression targets. They are
//! computed only from training frames and only on request, and saved as a JSON artefact beside
//! the model that used them.

use std::path::Path;

use crate::atomic::write_bytes_atomic;
use crate::text::read_to_string;
use crate::{DataError, Dataset, Split};

/// Per-axis mean and (population) standard deviation of the training camera positions, metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseStats {
    pub mean: [f64; 3],
    pub std: [f64; 3],
}

impl PoseStats {
    /// From the training split of `dataset` (never the test split).
    pub fn from_dataset(dataset: &Dataset) -> Result<PoseStats, DataError> {
        let positions: Vec<[f64; 3]> = dataset.frames(Split::Train).map(|f| f.pose.position()).collect();
        PoseStats::from_positions(&positions).ok_or_else(|| {
            DataError::file(
                &dataset.root,
                "no training frames to compute pose statistics from",
            )
        })
    }

    /// From a list of positions; `None` if it is empty.
    pub fn from_positions(positions: &[[f64; 3]]) -> Option<PoseStats> {
        if positions.is_empty() {
            return None;
        }
        let n = positions.len() as f64;
        let mean: [f64; 3] = std::array::from_fn(|k| positions.iter().map(|p| p[k]).sum::<f64>() / n);
        let std = std::array::from_fn(|k| {
            (positions.iter().map(|p| (p[k] - mean[k]).powi(2)).sum::<f64>() / n).sqrt()
        });
        Some(PoseStats { mean, std })
    }

    /// `(t − mean) / std` per axis; an axis with zero spread is only centred.
    pub fn normalize(&self, t: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| (t[k] - self.mean[k]) / self.scale(k))
    }

    /// Inverse of [`PoseStats::normalize`].
    pub fn denormalize(&self, n: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| n[k] * self.scale(k) + self.mean[k])
    }

    fn scale(&self, k: usize) -> f64 {
        if self.std[k] > 0.0 { self.std[k] } else { 1.0 }
    }

    /// Writes the statistics as JSON (atomically).
    /// One line: the statistics over `frames` training frames, written to `path`.
    pub fn describe(&self, frames: usize, path: &Path) -> String {
        let [m, s] = [self.mean, self.std];
        format!(
            "training frames {frames}: mean [{:.4}, {:.4}, {:.4}] m, std [{:.4}, {:.4}, {:.4}] m -> {}",
            m[0],
            m[1],
            m[2],
            s[0],
            s[1],
            s[2],
            path.display()
        )
    }

    pub fn save(&self, path: &Path) -> Result<(), DataError> {
        let json = serde_json::to_string_pretty(self).map_err(|e| DataError::file(path, e.to_string()))?;
        write_bytes_atomic(path, json.as_bytes())
    }

    /// Reads statistics written by [`PoseStats::save`].
    pub fn load(path: &Path) -> Result<PoseStats, DataError> {
        let text = read_to_string(path)?;
        let stats: PoseStats = serde_json::from_str(&text)
            .map_err(|e| DataError::line(path, e.line().max(1), format!("bad pose statistics: {e}")))?;
        if !stats.mean.iter().chain(&stats.std).all(|v| v.is_finite()) || stats.std.iter().any(|&s| s < 0.0) {
            return Err(DataError::file(
                path,
                "pose statistics must be finite with non-negative std",
            ));
        }
        Ok(stats)
    }
}
