//! Every artefact of an evaluated scene, and of a set of scenes:
//!
//! ```text
//! <out>/metrics.json, table.md                  over all scenes (Table 1 layout)
//! <out>/<scene>/...                             see [`write_scene_outputs`]
//! <out>/<scene>/smoothing_lambda.json           the smoothing baseline's λ search
//! <out>/<scene>/bayesian_variance.csv           Bayesian PoseNet's per-frame spread
//! <out>/<scene>/uncertainty/mixtures.{json,csv} mixture-density output per frame
//! <out>/<scene>/uncertainty/calibration.json    its calibration on the test split
//! <out>/<scene>/uncertainty/calibration_scaled.json  after the held-out σ scale
//! <out>/<scene>/uncertainty/density_<seq>_<axis>.png
//! ```

use std::path::Path;

use serde::Serialize;

use super::names::{VIDLOC_MIXTURE, sort_columns};
use super::scene::{SceneEvaluation, SmoothingChoice};
use crate::csv_file::{fixed, write_csv};
use crate::plots::{PlotStyle, plot_density};
use crate::uncertainty::{
    Calibration, FrameMixture, calibration, calibration_markdown_in, scale_sigmas, write_mixtures_csv,
    write_mixtures_json,
};
use crate::{
    EvalError, MetricsFile, Report, slug, write_metrics_and_table, write_scene_outputs, write_string_atomic,
};

/// `calibration_scaled.json`.
#[derive(Serialize)]
struct ScaledCalibration<'a> {
    sigma_scale: f64,
    fitted_on: &'a [String],
    calibration: &'a Calibration,
}

fn write_json(path: &Path, value: &impl Serialize) -> Result<(), EvalError> {
    let text = serde_json::to_string_pretty(value).map_err(|source| EvalError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_string_atomic(path, &(text + "\n"))
}

/// Write every scene (in `out/<scene>/`), then `metrics.json` and `table.md` over all of them,
/// and describe them in `report`; returns the calibrations and the table.
pub fn write_all(
    out: &Path,
    scenes: &[SceneEvaluation],
    report: &mut Report,
    style: &PlotStyle,
) -> Result<(Vec<(String, Calibration)>, String), EvalError> {
    let mut columns: Vec<String> = Vec::new();
    for s in scenes {
        for m in &s.methods {
            if !columns.contains(&m.method) {
                columns.push(m.method.clone());
            }
        }
    }
    sort_columns(&mut columns);
    let mut metrics = MetricsFile::default();
    for s in scenes {
        metrics.add_scene(&s.info.name, &s.methods);
        if let Some(ambiguous) = &s.ambiguous_frames {
            metrics.add_ambiguity(&s.info.name, &s.methods, ambiguous);
        }
    }
    let infos: Vec<_> = scenes.iter().map(|s| s.info.clone()).collect();
    let table = write_metrics_and_table(out, &metrics, &infos, &columns)?;
    report.heading("Results (median translation and rotation error on the test split)");
    report.paragraph(&table);
    report.heading("Relative pose error (test split, pairs within each sequence)");
    report.paragraph(
        "The error of the motion between two frames with an estimate, Δ frames apart (per frame: \
         Δ = 1; over 1 s: Δ = the frame rate), over every such pair of a sequence, as `evo_rpe \
         --delta Δ --delta_unit f --all_pairs` computes it on the pose logs (`<scene>/poses/`).",
    );
    report.paragraph(&crate::rpe::rpe_markdown(&metrics, &infos, &columns));
    let mut cals = Vec::new();
    for s in scenes {
        cals.extend(write_scene(&out.join(slug(&s.info.name)), out, s, report, style)?);
    }
    Ok((cals, table))
}

/// Write one scene's outputs into `dir` and describe them in `report` (figure paths relative
/// to `report_root`); returns the calibrations of its mixture output.
pub fn write_scene(
    dir: &Path,
    report_root: &Path,
    scene: &SceneEvaluation,
    report: &mut Report,
    style: &PlotStyle,
) -> Result<Vec<(String, Calibration)>, EvalError> {
    let outputs = write_scene_outputs(dir, &scene.methods, style)?;
    let rel = |p: &Path| {
        let full = dir.join(p);
        full.strip_prefix(report_root)
            .map(Path::to_path_buf)
            .unwrap_or(full)
    };
    report.heading(&format!("Scene {}", scene.info.name));
    if let Some(choice) = &scene.smoothing {
        write_json(&dir.join("smoothing_lambda.json"), &choice.search)?;
        report.paragraph(&smoothing_note(choice, scene.info.units.symbol()));
    }
    if !scene.bayesian_spread.is_empty() {
        let header = [
            "sequence",
            "frame",
            "var_x_m2",
            "var_y_m2",
            "var_z_m2",
            "rotation_std_deg",
        ];
        let rows = scene.bayesian_spread.iter().flat_map(|(seq, est)| {
            est.iter().enumerate().map(move |(i, e)| {
                let mut row = vec![seq.clone(), i.to_string()];
                row.extend(e.translation_var.iter().map(|v| format!("{v:.6e}")));
                row.push(fixed(e.rotation_std_deg, 4));
                row
            })
        });
        write_csv(&dir.join("bayesian_variance.csv"), &header, rows)?;
    }
    for (p, caption) in &outputs.plots {
        report.image(&rel(p), caption);
    }
    match &scene.mixtures {
        Some(frames) => write_uncertainty(dir, report_root, scene, frames, report, style),
        None => Ok(Vec::new()),
    }
}

/// `unit`: of the dataset's positions (`m`, or `units` where unscaled).
fn smoothing_note(choice: &SmoothingChoice, unit: &str) -> String {
    let search = &choice.search;
    format!(
        "Smoothing baseline: λ chosen on PoseNet's predictions for {} ({}) from {} grid values: \
         λ_translation = {:.3e}, λ_rotation = {:.3e} (median error there {:.3} {unit}).",
        choice.sequences.join(", "),
        if choice.held_out {
            "held out from training"
        } else {
            "trained on: the run held nothing out"
        },
        search.grid.len(),
        search.chosen.translation,
        search.chosen.rotation,
        search
            .grid
            .iter()
            .zip(&search.median_translation_m)
            .find(|(l, _)| **l == search.chosen.translation)
            .map(|(_, m)| *m)
            .unwrap_or(f64::NAN),
    )
}

/// The mixture output's files under `dir/uncertainty/`.
fn write_uncertainty(
    dir: &Path,
    report_root: &Path,
    scene: &SceneEvaluation,
    frames: &[FrameMixture],
    report: &mut Report,
    style: &PlotStyle,
) -> Result<Vec<(String, Calibration)>, EvalError> {
    let mut cals = Vec::new();
    let udir = dir.join("uncertainty");
    write_mixtures_json(&udir.join("mixtures.json"), frames)?;
    write_mixtures_csv(&udir.join("mixtures.csv"), frames)?;
    let c = calibration(frames)?;
    write_json(&udir.join("calibration.json"), &c)?;
    report.paragraph(&format!(
        "Uncertainty of {VIDLOC_MIXTURE} (camera position, test split):"
    ));
    report.paragraph(&calibration_markdown_in(&c, scene.info.units));
    cals.push((scene.info.name.clone(), c));
    if let Some((scale, fitted_on)) = &scene.sigma_scale {
        let scaled = calibration(&scale_sigmas(frames, *scale))?;
        write_json(
            &udir.join("calibration_scaled.json"),
            &ScaledCalibration {
                sigma_scale: *scale,
                fitted_on,
                calibration: &scaled,
            },
        )?;
        let label = format!(
            "{}, every σ × {scale:.2}, the factor that puts 68.3 % of {} inside the 1σ ball",
            scene.info.name,
            fitted_on.join(", ")
        );
        report.paragraph(&format!(
            "Recalibrated ({label}; never fitted on the test split):"
        ));
        report.paragraph(&calibration_markdown_in(&scaled, scene.info.units));
        cals.push((label, scaled));
    }
    let mut seqs: Vec<&str> = frames.iter().map(|f| f.sequence.as_str()).collect();
    seqs.dedup();
    for seq in seqs {
        let fs: Vec<FrameMixture> = frames.iter().filter(|f| f.sequence == seq).cloned().collect();
        let axis = widest_axis(&fs);
        let name = ["x", "y", "z"][axis];
        let p = udir.join(format!("density_{}_{name}.png", slug(seq)));
        plot_density(&p, &fs, axis, style)?;
        let caption = format!("{seq}: predicted density of {name} over time, ground truth in red");
        report.image(p.strip_prefix(report_root).unwrap_or(&p), &caption);
    }
    Ok(cals)
}

/// The position axis along which the ground truth moves most.
fn widest_axis(frames: &[FrameMixture]) -> usize {
    let spread = |a: usize| {
        let v = frames.iter().map(|f| f.truth[a]);
        v.clone().fold(f64::NEG_INFINITY, f64::max) - v.fold(f64::INFINITY, f64::min)
    };
    (0..3)
        .max_by(|&a, &b| spread(a).total_cmp(&spread(b)))
        .unwrap_or(0)
}
