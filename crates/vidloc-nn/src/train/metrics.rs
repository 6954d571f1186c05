//! Per-epoch metrics (`metrics.jsonl`) and the run log (`train.log`).

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use vidloc_data::DataError;

/// One line of `metrics.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpochMetrics {
    /// 1-based epoch number.
    pub epoch: usize,
    /// Mean training loss over the epoch's batches.
    pub train_loss: f64,
    /// Validation median translation error, metres (absent under `data.validation = "none"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_median_translation_m: Option<f64>,
    /// Validation median rotation error, degrees (absent under `data.validation = "none"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub val_median_rotation_deg: Option<f64>,
    /// Wall-clock seconds of the epoch (training and validation).
    pub seconds: f64,
    /// Training frames per second (frames of all samples / training time).
    pub frames_per_second: f64,
    /// Adam steps taken from the start of the run to the end of this epoch (0 in files written
    /// before it was recorded).
    #[serde(default)]
    pub steps: usize,
}

/// Reads `metrics.jsonl`; a missing file is empty. Errors name the file and line.
pub fn read(path: &Path) -> Result<Vec<EpochMetrics>, DataError> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(DataError::io(path, e)),
    };
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| serde_json::from_str(l).map_err(|e| DataError::line(path, i + 1, e.to_string())))
        .collect()
}

/// Rewrites `metrics.jsonl` atomically with `metrics` (used on resume to drop epochs after the
/// checkpoint).
pub fn rewrite(path: &Path, metrics: &[EpochMetrics]) -> std::io::Result<()> {
    let mut text = String::new();
    for m in metrics {
        text.push_str(&serde_json::to_string(m).map_err(std::io::Error::other)?);
        text.push('\n');
    }
    vidloc_data::atomic::write_bytes(path, text.as_bytes())
}

/// Appends one line (flushed and synced, so a kill right after leaves the line complete).
pub fn append(path: &Path, metrics: &EpochMetrics) -> std::io::Result<()> {
    let mut file = std::fs::OpenOptions::new().create(true).append(true).open(path)?;
    writeln!(
        file,
        "{}",
        serde_json::to_string(metrics).expect("metrics serialise")
    )?;
    file.sync_data()
}

/// `train.log`: timestamped lines, also echoed to stderr when asked.
#[derive(Debug)]
pub struct RunLog {
    path: PathBuf,
    echo: bool,
    start: std::time::Instant,
}

impl RunLog {
    /// Appends to `path`.
    pub fn new(path: PathBuf, echo: bool) -> RunLog {
        RunLog {
            path,
            echo,
            start: std::time::Instant::now(),
        }
    }

    /// Logs one line. A log that cannot be written is reported once on stderr, never fatal.
    /// A line the user must see even with progress off (a warning): logged, and on stderr.
    pub fn warning(&self, message: &str) {
        self.line(message);
        if !self.echo {
            eprintln!("{message}");
        }
    }

    pub fn line(&self, message: &str) {
        let line = format!("[{:8.1}s] {message}", self.start.elapsed().as_secs_f64());
        if self.echo {
            eprintln!("{message}");
        }
        let written = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .and_then(|mut f| writeln!(f, "{line}"));
        if let Err(e) = written {
            eprintln!("warning: {}: {e}", self.path.display());
        }
    }
}
