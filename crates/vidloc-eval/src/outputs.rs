//! Everything written for one scene's evaluation, in one place so that `vidloc eval`, the demo
//! and the forest share a layout:
//!
//! ```text
//! <dir>/poses/<method-slug>/<sequence>.txt   TUM pose logs (and poses/groundtruth/)
//! <dir>/evo/<method-slug>.txt, evo/gt.txt    the same concatenated over the scene's sequences
//! <dir>/errors.csv                           per-frame errors of every method
//! <dir>/plots/top_<sequence>.png             top view, one panel per method over the ground truth
//! <dir>/plots/axes_<sequence>.png            x, y, z, roll, pitch, yaw against time
//! <dir>/plots/error_cdf.png, error_hist.png  translation error distributions
//! <dir>/plots/*.svg                          every figure again as SVG
//! ```
//!
//! and, over all scenes, `metrics.json` and `table.md` ([`write_summary`]).

use std::path::{Path, PathBuf};

use crate::atomic::write_string_atomic;
use crate::plots::{PlotStyle, plot_error_cdf, plot_error_histogram, plot_pose_axes, plot_top_view};
use crate::tum::{concatenated, write_estimates_tum, write_truth_tum, write_tum};
use crate::{EvalError, MethodResult, MetricsFile, SceneInfo, markdown_table, slug, write_errors_csv};

/// The files written for a scene, relative to its directory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneOutputs {
    /// Pose logs.
    pub pose_logs: Vec<PathBuf>,
    /// The per-frame error CSV.
    pub errors_csv: PathBuf,
    /// Figures, with a one-line description each.
    pub plots: Vec<(PathBuf, String)>,
}

/// Write the pose logs, error CSV and figures of `methods` (all evaluated on the same test
/// frames) into `dir`.
pub fn write_scene_outputs(
    dir: &Path,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<SceneOutputs, EvalError> {
    let mut out = SceneOutputs {
        errors_csv: PathBuf::from("errors.csv"),
        ..Default::default()
    };
    let Some(first) = methods.first() else {
        return Err(EvalError::Invalid(format!(
            "{}: no methods to write",
            dir.display()
        )));
    };
    for s in &first.sequences {
        let rel = PathBuf::from("poses")
            .join("groundtruth")
            .join(format!("{}.txt", slug(&s.sequence)));
        write_truth_tum(&dir.join(&rel), s)?;
        out.pose_logs.push(rel);
    }
    for m in methods {
        for s in &m.sequences {
            let rel = PathBuf::from("poses")
                .join(m.slug())
                .join(format!("{}.txt", slug(&s.sequence)));
            write_estimates_tum(&dir.join(&rel), s)?;
            out.pose_logs.push(rel);
        }
    }
    // One log per method over the whole scene (and the ground truth), for tools that take one
    // trajectory: each sequence starts `tum::SEQUENCE_GAP_S` after the previous one ends.
    let rel = PathBuf::from("evo").join("gt.txt");
    write_tum(&dir.join(&rel), &concatenated(&first.sequences, true))?;
    out.pose_logs.push(rel);
    for m in methods {
        let rel = PathBuf::from("evo").join(format!("{}.txt", m.slug()));
        write_tum(&dir.join(&rel), &concatenated(&m.sequences, false))?;
        out.pose_logs.push(rel);
    }
    write_errors_csv(&dir.join(&out.errors_csv), methods)?;
    for s in &first.sequences {
        let rel = PathBuf::from("plots").join(format!("top_{}.png", slug(&s.sequence)));
        plot_top_view(&dir.join(&rel), &s.sequence, methods, style)?;
        out.plots.push((
            rel,
            format!("{}: top view, each method over the ground truth", s.sequence),
        ));
        let rel = PathBuf::from("plots").join(format!("axes_{}.png", slug(&s.sequence)));
        plot_pose_axes(&dir.join(&rel), &s.sequence, methods, style)?;
        out.plots.push((
            rel,
            format!("{}: x, y, z, roll, pitch, yaw against time", s.sequence),
        ));
    }
    let rel = PathBuf::from("plots").join("error_cdf.png");
    plot_error_cdf(&dir.join(&rel), methods, style)?;
    out.plots.push((rel, "translation error CDF".into()));
    let rel = PathBuf::from("plots").join("error_hist.png");
    plot_error_histogram(&dir.join(&rel), methods, style)?;
    out.plots.push((rel, "translation error histogram".into()));
    Ok(out)
}

/// Write `metrics.json` and `table.md` (the Table-1 layout) for several scenes into `dir`, with
/// the methods as columns in the order given; returns the metrics and the table.
pub fn write_summary(
    dir: &Path,
    scenes: &[(SceneInfo, Vec<MethodResult>)],
    methods: &[String],
) -> Result<(MetricsFile, String), EvalError> {
    let mut metrics = MetricsFile::default();
    for (info, results) in scenes {
        metrics.add_scene(&info.name, results);
    }
    let infos: Vec<SceneInfo> = scenes.iter().map(|(i, _)| i.clone()).collect();
    let table = write_metrics_and_table(dir, &metrics, &infos, methods)?;
    Ok((metrics, table))
}

/// Write `metrics` as `metrics.json` and its Table-1 layout over `scenes` (methods as columns in
/// the order given) as `table.md` into `dir`; returns the table.
pub fn write_metrics_and_table(
    dir: &Path,
    metrics: &MetricsFile,
    scenes: &[SceneInfo],
    methods: &[String],
) -> Result<String, EvalError> {
    metrics.write(&dir.join("metrics.json"))?;
    let table = markdown_table(scenes, methods, metrics);
    write_string_atomic(&dir.join("table.md"), &table)?;
    Ok(table)
}
