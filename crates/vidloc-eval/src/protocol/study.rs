//! The window-length study with its files.

use std::path::Path;

use vidloc_data::Dataset;
use vidloc_data::progress::bar;

use super::names::{POSENET, is_method};
use super::scene::SceneEvaluation;
use crate::pipeline::{PoseRegressor, window_lengths};
use crate::plots::{PlotStyle, WindowReference, plot_window_study};
use crate::window::{window_markdown, write_window_csv};
use crate::{EvalError, MethodMetrics, WindowRow, write_string_atomic};

/// The file names of the study, in its output directory.
pub const WINDOW_CSV: &str = "window_length.csv";
/// Markdown table with the notes.
pub const WINDOW_MD: &str = "window_length.md";
/// The curve.
pub const WINDOW_PNG: &str = "window_length.png";

/// The rows of the study and its notes (lengths left out and why).
#[derive(Debug, Clone)]
pub struct WindowStudy {
    /// One row per evaluated length, in the order given.
    pub rows: Vec<WindowRow>,
    /// Lengths left out and why.
    pub notes: Vec<String>,
}

/// Evaluate `model` on the test split with clips of each of `lengths` and write
/// `window_length.csv`, `.md` (with the notes) and `.png` / `.svg` into `out`; the figure draws
/// `reference` (a single-frame method's median on the same frames, see [`posenet_reference`])
/// as a horizontal line.
pub fn window_length_study(
    model: &dyn PoseRegressor,
    dataset: &Dataset,
    lengths: &[usize],
    reference: Option<&WindowReference>,
    out: &Path,
    style: &PlotStyle,
) -> Result<WindowStudy, EvalError> {
    if lengths.is_empty() {
        return Err(EvalError::Invalid(
            "window-length study: give at least one window length".into(),
        ));
    }
    let pb = bar(lengths.len() as u64, "window lengths");
    let (rows, notes) = window_lengths(model, dataset, lengths, |t| {
        pb.set_message(format!("window length T={t}"));
        pb.inc(1);
    })?;
    pb.finish_and_clear();
    if rows.is_empty() {
        return Err(EvalError::Invalid(format!(
            "no window length fits the test sequences: {}",
            notes.join("; ")
        )));
    }
    write_window_csv(&out.join(WINDOW_CSV), &rows)?;
    let mut md = window_markdown(&rows);
    for n in &notes {
        md += &format!("\nNote: {n}\n");
    }
    write_string_atomic(&out.join(WINDOW_MD), &md)?;
    plot_window_study(&out.join(WINDOW_PNG), &rows, reference, style)?;
    Ok(WindowStudy { rows, notes })
}

/// PoseNet's median translation error on `scene`, the window-length figure's reference line.
pub fn posenet_reference(scene: &SceneEvaluation) -> Option<WindowReference> {
    scene
        .methods
        .iter()
        .find(|m| is_method(&m.method, POSENET))
        .and_then(|m| {
            MethodMetrics::of(m)
                .median_translation_m
                .map(|e| WindowReference {
                    method: m.method.clone(),
                    median_translation_m: e,
                })
        })
}
