//! The window-length study (the paper's Figure "effect of window length"): VidLoc evaluated with
//! clips of T frames for several T. The paper insists that the error is averaged over the same
//! frames for every T; [`window_study`] enforces it by refusing results whose frame sets differ,
//! and [`usable_lengths`] drops lengths that some test sequence is too short for (with a note),
//! rather than evaluating those lengths on fewer frames.

use std::collections::BTreeSet;
use std::path::Path;

use crate::csv_file::{fixed, write_csv};
use crate::{EvalError, MethodMetrics, MethodResult};

/// One point of the study.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowRow {
    /// Window length T in frames.
    pub length: usize,
    /// Metrics over the common frame set.
    pub metrics: MethodMetrics,
}

/// Split `lengths` into those every sequence can hold (sorted, deduplicated) and one note per
/// dropped length.
pub fn usable_lengths(lengths: &[usize], sequence_lengths: &[usize]) -> (Vec<usize>, Vec<String>) {
    let shortest = sequence_lengths.iter().copied().min().unwrap_or(0);
    let mut keep = BTreeSet::new();
    let mut notes = Vec::new();
    for &t in lengths {
        if t == 0 {
            notes.push("window length 0 skipped: a window holds at least one frame".to_string());
        } else if t > shortest {
            notes.push(format!(
                "window length {t} skipped: the shortest test sequence has {shortest} frames"
            ));
        } else {
            keep.insert(t);
        }
    }
    (keep.into_iter().collect(), notes)
}

/// The frames with an estimate, as (sequence, frame index).
fn frame_set(r: &MethodResult) -> BTreeSet<(String, usize)> {
    r.sequences
        .iter()
        .flat_map(|s| {
            s.frames
                .iter()
                .filter(|f| f.estimate.is_some())
                .map(|f| (s.sequence.clone(), f.index))
        })
        .collect()
}

/// Metrics per window length. Every result must cover exactly the same frames.
pub fn window_study(results: &[(usize, MethodResult)]) -> Result<Vec<WindowRow>, EvalError> {
    let Some((t0, first)) = results.first() else {
        return Err(EvalError::Invalid(
            "window-length study: no window lengths to evaluate".into(),
        ));
    };
    let reference = frame_set(first);
    let mut rows = Vec::new();
    for (t, r) in results {
        let set = frame_set(r);
        if set != reference {
            return Err(EvalError::Invalid(format!(
                "window-length study: length {t} covers {} frames but length {t0} covers {}; \
                 the frame set must be the same for every length",
                set.len(),
                reference.len()
            )));
        }
        rows.push(WindowRow {
            length: *t,
            metrics: MethodMetrics::of(r),
        });
    }
    Ok(rows)
}

/// Write the study as CSV: `length,frames,median_translation_m,answered_mean_translation_m,
/// median_rotation_deg,answered_mean_rotation_deg,pct_5cm_5deg` (`frames`: frames with an
/// estimate; medians over all frames, empty when infinite; means over the answered frames).
pub fn write_window_csv(path: &Path, rows: &[WindowRow]) -> Result<(), EvalError> {
    let header = [
        "length",
        "frames",
        "median_translation_m",
        "answered_mean_translation_m",
        "median_rotation_deg",
        "answered_mean_rotation_deg",
        "pct_5cm_5deg",
    ];
    let records = rows.iter().map(|r| {
        let m = &r.metrics;
        vec![
            r.length.to_string(),
            (m.frames - m.frames_without_estimate).to_string(),
            fixed(m.median_translation_m, 6),
            fixed(m.answered_mean_translation_m, 6),
            fixed(m.median_rotation_deg, 6),
            fixed(m.answered_mean_rotation_deg, 6),
            format!("{:.3}", m.pct_5cm_5deg),
        ]
    });
    write_csv(path, &header, records)
}

/// The study as a Markdown table.
pub fn window_markdown(rows: &[WindowRow]) -> String {
    let mut s = String::from(
        "| Window length T | Frames | Median translation | Median rotation |\n|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let m = &r.metrics;
        s += &format!(
            "| {} | {} | {} | {} |\n",
            r.length,
            m.frames - m.frames_without_estimate,
            m.median_translation_m
                .map(|v| format!("{v:.3} m"))
                .unwrap_or("–".into()),
            m.median_rotation_deg
                .map(|v| format!("{v:.2}°"))
                .unwrap_or("–".into()),
        );
    }
    s
}
