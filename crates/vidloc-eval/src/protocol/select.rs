//! Choosing VidLoc's evaluation window on held-out training frames.

use vidloc_data::Dataset;
use vidloc_geometry::{frame_error, median};

use super::run::TrainedRun;
use crate::EvalError;

/// The window a run is evaluated with, and how it was chosen.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowChoice {
    /// The chosen length T.
    pub window: usize,
    /// Median translation error (m) of every candidate on the selection sequences.
    pub scores: Vec<(usize, f64)>,
    /// The selection sequences.
    pub sequences: Vec<String>,
    /// Whether they were held out from training (else: the training split).
    pub held_out: bool,
}

impl WindowChoice {
    /// One sentence for the report.
    pub fn note(&self) -> String {
        let listed: Vec<String> = self
            .scores
            .iter()
            .map(|(t, e)| format!("T={t}: {e:.3} m"))
            .collect();
        format!(
            "T = {} (median error on {} {}: {})",
            self.window,
            self.sequences.join(", "),
            if self.held_out {
                "(held out from training)"
            } else {
                "(training split)"
            },
            listed.join(", ")
        )
    }
}

/// The candidate window with the lowest median translation error on the training sequences
/// `run` held out from training (see [`TrainedRun::selection`]).
pub fn choose_window(
    run: &dyn TrainedRun,
    dataset: &Dataset,
    candidates: &[usize],
) -> Result<WindowChoice, EvalError> {
    let frames = run.selection(dataset)?;
    let mut scores = Vec::new();
    for &t in candidates {
        let mut errors = Vec::new();
        for seq in &frames.sequences {
            let poses = run.predict(seq, Some(t))?;
            errors.extend(
                seq.frames
                    .iter()
                    .zip(&poses)
                    .map(|(f, p)| frame_error(p, &f.pose).translation_m),
            );
        }
        scores.push((t, median(&errors)));
    }
    let window = scores
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|s| s.0)
        .ok_or_else(|| EvalError::Invalid("no window candidates".into()))?;
    Ok(WindowChoice {
        window,
        scores,
        sequences: frames.labels,
        held_out: frames.held_out,
    })
}
