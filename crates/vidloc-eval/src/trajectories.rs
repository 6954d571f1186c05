//! The paper's outdoor (RobotCar) figures: VidLoc's estimated trajectories for several window
//! lengths T drawn over the ground truth, one top view per test sequence, and the distribution
//! of the translation error (CDF and histogram) at the longest window. Every figure has the CSV
//! of its numbers beside it, and the metrics per T are evaluated over the same frames (as in the
//! window-length study).
//!
//! Files written to `out`:
//!
//! * `trajectory_<sequence>.png` / `.svg` / `.csv`: top view (equal axis scales, one panel per T)
//!   and, per frame,
//!   `frame,timestamp,gt_x,gt_y,gt_z` then `x,y,z` of the estimate for each T;
//! * `error_cdf_T<T>.png` / `.svg` / `.csv` (`translation_m,fraction`: the steps of the CDF, frames
//!   without an estimate never reached), `error_histogram_T<T>.png` / `.svg` / `.csv`
//!   (`bin_start_m,bin_end_m,fraction`, bins up to the figure's axis end), `errors_T<T>.csv` (per-frame errors);
//! * `trajectories.csv` / `.md`: median and mean errors per T (with the notes on skipped T).

use std::path::{Path, PathBuf};

use vidloc_data::{Dataset, Split};

use crate::atomic::write_atomic;
use crate::pipeline::{PoseRegressor, regress};
use crate::plots::{
    PlotStyle, draw_top_view, error_histogram, floor_axes, method_color, plot_error_cdf,
    plot_error_histogram, svg_path,
};
use crate::window::{usable_lengths, window_markdown, window_study, write_window_csv};
use crate::{EvalError, MethodResult, WindowRow, slug, write_errors_csv, write_string_atomic};

/// What the study found and wrote.
#[derive(Debug, Clone)]
pub struct TrajectoryStudy {
    /// Metrics per window length, over the same test frames.
    pub rows: Vec<WindowRow>,
    /// The window length of the CDF and histogram.
    pub cdf_length: usize,
    /// Window lengths skipped (too long for a test sequence), or a CDF length replaced.
    pub notes: Vec<String>,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// Which windows the study evaluates.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TrajectorySpec {
    /// Window lengths T, frames.
    pub lengths: Vec<usize>,
    /// The T of the error CDF and histogram (if it is not among the usable lengths, the longest
    /// usable one, with a note).
    pub distribution_at: usize,
}

impl Default for TrajectorySpec {
    /// The paper's RobotCar figure: T = 10, 20, 50, 100, distribution at 100.
    fn default() -> Self {
        TrajectorySpec {
            lengths: vec![10, 20, 50, 100],
            distribution_at: 100,
        }
    }
}

/// Runs `model` (named `method` in the figures, e.g. `VidLoc`) on the test split of `dataset`
/// with clips of each of `spec`'s lengths and writes the figures and tables to `out`.
/// `progress` is called with each T once evaluated.
pub fn trajectory_study(
    method: &str,
    model: &dyn PoseRegressor,
    dataset: &Dataset,
    spec: &TrajectorySpec,
    out: &Path,
    style: &PlotStyle,
    mut progress: impl FnMut(usize),
) -> Result<TrajectoryStudy, EvalError> {
    let (lengths, cdf_length) = (&spec.lengths, spec.distribution_at);
    let seq_lens: Vec<usize> = dataset.sequences(Split::Test).map(|s| s.frames.len()).collect();
    let (keep, mut notes) = usable_lengths(lengths, &seq_lens);
    let Some(&longest) = keep.last() else {
        return Err(EvalError::Invalid(format!(
            "trajectories: no window length fits the test sequences ({})",
            notes.join("; ")
        )));
    };
    let mut results: Vec<(usize, MethodResult)> = Vec::new();
    for &t in &keep {
        results.push((
            t,
            regress(&format!("{method} T={t}"), model, dataset, Split::Test, Some(t))?,
        ));
        progress(t);
    }
    let rows = window_study(&results)?;
    let cdf_at = if keep.contains(&cdf_length) {
        cdf_length
    } else {
        notes.push(format!(
            "error distribution drawn at T={longest}: T={cdf_length} is not among the evaluated lengths"
        ));
        longest
    };
    let mut files = Vec::new();
    // A figure's SVG is recorded beside its PNG.
    let mut record = |p: PathBuf| -> PathBuf {
        files.push(p.clone());
        if p.extension().is_some_and(|e| e == "png") {
            files.push(svg_path(&p));
        }
        p
    };

    let sequences: Vec<String> = results[0]
        .1
        .sequences
        .iter()
        .map(|s| s.sequence.clone())
        .collect();
    for seq in &sequences {
        let of = |r: &MethodResult| r.sequences.iter().find(|s| &s.sequence == seq).cloned();
        let per_t: Vec<(usize, crate::SequenceResult)> = results
            .iter()
            .filter_map(|(t, r)| of(r).map(|s| (*t, s)))
            .collect();
        let gt: Vec<[f64; 3]> = per_t[0].1.frames.iter().map(|f| f.truth.position()).collect();
        let series: Vec<(String, _, Vec<Option<[f64; 3]>>)> = per_t
            .iter()
            .enumerate()
            .map(|(k, (t, s))| {
                let pts = s
                    .frames
                    .iter()
                    .map(|f| f.estimate.map(|e| e.position()))
                    .collect();
                (format!("{method} T={t}"), method_color(k), pts)
            })
            .collect();
        let name = slug(seq);
        let axes = floor_axes(&gt);
        draw_top_view(
            &record(out.join(format!("trajectory_{name}.png"))),
            &format!("{seq}: {method} trajectories, top view"),
            axes,
            &gt,
            &series,
            style,
        )?;
        write_atomic(&record(out.join(format!("trajectory_{name}.csv"))), |w| {
            write!(w, "frame,timestamp,gt_x,gt_y,gt_z")?;
            for (t, _) in &per_t {
                write!(w, ",t{t}_x,t{t}_y,t{t}_z")?;
            }
            writeln!(w)?;
            for (i, f) in per_t[0].1.frames.iter().enumerate() {
                let g = f.truth.position();
                write!(
                    w,
                    "{},{:.6},{:.6},{:.6},{:.6}",
                    f.index, f.timestamp, g[0], g[1], g[2]
                )?;
                for (_, s) in &per_t {
                    match s.frames[i].estimate {
                        Some(e) => {
                            let p = e.position();
                            write!(w, ",{:.6},{:.6},{:.6}", p[0], p[1], p[2])?
                        }
                        None => write!(w, ",,,")?,
                    }
                }
                writeln!(w)?;
            }
            Ok(())
        })?;
    }

    let at = &results
        .iter()
        .find(|(t, _)| *t == cdf_at)
        .expect("cdf_at is kept")
        .1;
    let at = std::slice::from_ref(at);
    plot_error_cdf(&record(out.join(format!("error_cdf_T{cdf_at}.png"))), at, style)?;
    plot_error_histogram(
        &record(out.join(format!("error_histogram_T{cdf_at}.png"))),
        at,
        style,
    )?;
    write_errors_csv(&record(out.join(format!("errors_T{cdf_at}.csv"))), at)?;
    let mut errors: Vec<f64> = at[0].errors().iter().map(|e| e.translation_m).collect();
    errors.sort_by(f64::total_cmp);
    let total = at[0].frames().count().max(1) as f64;
    write_atomic(&record(out.join(format!("error_cdf_T{cdf_at}.csv"))), |w| {
        writeln!(w, "translation_m,fraction")?;
        for (i, e) in errors.iter().enumerate() {
            writeln!(w, "{e:.6},{:.6}", (i + 1) as f64 / total)?;
        }
        Ok(())
    })?;
    let (width, hist) = error_histogram(at);
    write_atomic(&record(out.join(format!("error_histogram_T{cdf_at}.csv"))), |w| {
        writeln!(w, "bin_start_m,bin_end_m,fraction")?;
        for (b, fraction) in hist[0].iter().enumerate() {
            writeln!(
                w,
                "{:.6},{:.6},{fraction:.6}",
                b as f64 * width,
                (b + 1) as f64 * width
            )?;
        }
        Ok(())
    })?;

    write_window_csv(&record(out.join("trajectories.csv")), &rows)?;
    let mut md = window_markdown(&rows);
    for n in &notes {
        md += &format!("\nNote: {n}\n");
    }
    write_string_atomic(&record(out.join("trajectories.md")), &md)?;
    Ok(TrajectoryStudy {
        rows,
        cdf_length: cdf_at,
        notes,
        files,
    })
}
