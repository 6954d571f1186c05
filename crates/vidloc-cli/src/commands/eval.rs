//! `vidloc eval`: evaluate trained runs on a dataset's test split and write every output of
//! `vidloc-eval` — per-frame TUM pose logs, the per-frame error CSV, `metrics.json`, the
//! Table-1-style `table.md`, figures and `report.md`.
//!
//! Methods derived from the runs, as in the paper's Table 1: a PoseNet run gives **PoseNet**,
//! **Bayesian PoseNet** (MC dropout) and the **Smoothing baseline** (splines over PoseNet's
//! estimates, λ chosen on training-split predictions); a VidLoc run gives **VidLoc**; a
//! mixture-density run gives **VidLoc (mixture)** plus its calibration and density figures.
//! Other methods' pose logs (e.g. the SCoRe Forest's) join the table with `--poses NAME=DIR`.
//! The demo reuses [`evaluate_scene`] and [`write_scene`].

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use burn::prelude::Device;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use vidloc_data::holdout::{HoldOut, SelectionFrames};
use vidloc_data::{Dataset, Sequence, Split};
use vidloc_eval::bayesian::{McEstimate, aggregate_samples};
use vidloc_eval::pipeline::{
    McSampler, MixtureModel, PoseRegressor, bayesian, mixtures, mixtures_of, regress, smoothing_baseline,
};
use vidloc_eval::plots::{PlotStyle, plot_density};
use vidloc_eval::smoothing::{LambdaSearch, default_lambda_grid};
use vidloc_eval::tum::read_tum;
use vidloc_eval::uncertainty::{
    Calibration, FrameMixture, MixtureComponent, calibration, calibration_markdown, fit_sigma_scale,
    scale_sigmas, write_mixtures_csv, write_mixtures_json,
};
use vidloc_eval::{
    EvalError, MethodResult, Report, SceneInfo, SequenceResult, method_result, scene_info, slug,
    write_scene_outputs, write_string_atomic, write_summary,
};
use vidloc_geometry::CamToWorld;
use vidloc_nn::config::ModelKind;
use vidloc_nn::predict::TrainedModel;

use super::device::DeviceArgs;

/// Evaluate trained runs on a dataset's test split: pose logs, error CSV, metrics.json,
/// table.md, figures and report.md.
#[derive(Args)]
pub struct EvalArgs {
    /// Run directory written by `vidloc train` (repeat for several models: PoseNet, VidLoc,
    /// VidLoc with mixture output).
    #[arg(long = "run", required = true, value_name = "RUN")]
    runs: Vec<PathBuf>,
    /// Dataset root (any layout `vidloc dataset info` reads); its test split is evaluated.
    #[arg(long)]
    data: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
    /// MC-dropout samples per frame for Bayesian PoseNet (0: leave Bayesian PoseNet out).
    #[arg(long, default_value_t = 20)]
    mc_samples: usize,
    /// Seed of the MC-dropout passes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Window length T for VidLoc runs (default: each run's training clip length).
    #[arg(long)]
    window: Option<usize>,
    /// Another method's TUM pose logs, `NAME=DIR` with one `DIR/<sequence>.txt` per test
    /// sequence (e.g. from `vidloc forest eval`); frames missing from a log count as "no estimate".
    #[arg(long = "poses", value_name = "NAME=DIR")]
    poses: Vec<String>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Run `vidloc eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    let poses = args
        .poses
        .iter()
        .map(|spec| {
            spec.split_once('=')
                .with_context(|| format!("--poses {spec:?}: expected NAME=DIR"))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let dataset =
        Dataset::open(&args.data).with_context(|| format!("opening dataset {}", args.data.display()))?;
    let device = args.device.select()?.device;
    let runs = args
        .runs
        .iter()
        .map(|r| LoadedRun::load(r, &device))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut extra = Vec::new();
    for (name, dir) in poses {
        extra.push(read_pose_logs(name, Path::new(dir), &dataset)?);
    }
    let options = EvalOptions {
        mc_samples: args.mc_samples,
        window: args.window,
        seed: args.seed,
    };
    let scene = evaluate_scene(&dataset, &runs, extra, &options)?;
    let mut report = Report::new(&format!("Evaluation of {}", dataset.name));
    let style = PlotStyle::detect();
    let (_, table) = write_all(&args.out, &[scene], &mut report, &style)?;
    report.write(&args.out.join("report.md"))?;
    print!("{table}");
    eprintln!("wrote {}", args.out.display());
    Ok(ExitCode::SUCCESS)
}

/// The compute device: burn's pure-Rust CPU backend.
pub fn device() -> Device {
    Device::flex()
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn bar(len: u64, message: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg:<28} [{bar:30}] {pos}/{len} {elapsed}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    pb.set_message(message.to_string());
    pb
}

/// How the derived methods are computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalOptions {
    /// MC-dropout samples per frame (0: no Bayesian PoseNet).
    pub mc_samples: usize,
    /// Window length for sequence models (`None`: the run's clip length).
    pub window: Option<usize>,
    /// Seed of the MC-dropout passes.
    pub seed: u64,
}

/// A trained run ready for inference.
pub struct LoadedRun {
    /// Run directory.
    pub dir: PathBuf,
    /// The model.
    pub model: TrainedModel,
}

impl LoadedRun {
    /// Load `run_dir` on `device`.
    pub fn load(run_dir: &Path, device: &Device) -> anyhow::Result<LoadedRun> {
        let model = TrainedModel::load(run_dir, device)
            .with_context(|| format!("loading trained run {}", run_dir.display()))?;
        Ok(LoadedRun {
            dir: run_dir.to_path_buf(),
            model,
        })
    }

    /// What the run is.
    pub fn kind(&self) -> ModelKind {
        self.model.config().model.kind
    }

    /// The table column of the run's own output.
    pub fn method_name(&self) -> &'static str {
        match self.kind() {
            ModelKind::PoseNet => POSENET,
            ModelKind::VidLoc => VIDLOC,
            ModelKind::VidLocMdn => VIDLOC_MIXTURE,
        }
    }

    /// The frames the run's selections (smoothing λ, window, σ scale) are made on: its
    /// validation frames under its own `data.validation` rule ([`HoldOut`]; the rule's warning,
    /// if any, is printed).
    pub fn selection(&self, dataset: &Dataset) -> anyhow::Result<SelectionFrames> {
        let rule = &self.model.config().data.validation;
        let hold_out = HoldOut::new(dataset, rule)
            .with_context(|| format!("the validation frames of {}", self.dir.display()))?;
        if let Some(warning) = &hold_out.warning {
            eprintln!("{warning}");
        }
        Ok(hold_out.selection(dataset))
    }
}

fn nn_error(e: impl std::fmt::Display) -> EvalError {
    EvalError::Invalid(format!("{e}"))
}

impl PoseRegressor for LoadedRun {
    fn predict(&self, seq: &Sequence, window: Option<usize>) -> Result<Vec<CamToWorld>, EvalError> {
        match window {
            None => self.model.predict_sequence(seq),
            Some(t) => self.model.predict_sequence_with_window(seq, t),
        }
        .map_err(nn_error)
    }
}

impl McSampler for LoadedRun {
    fn mc_dropout(&self, seq: &Sequence, n: usize, seed: u64) -> Result<Vec<McEstimate>, EvalError> {
        let samples = self.model.mc_dropout(seq, n, seed).map_err(nn_error)?;
        samples
            .iter()
            .zip(&seq.frames)
            .map(|(poses, frame)| {
                aggregate_samples(poses).ok_or_else(|| {
                    EvalError::Invalid(format!(
                        "no MC-dropout sample for {} frame {}",
                        seq.name, frame.index
                    ))
                })
            })
            .collect()
    }
}

impl MixtureModel for LoadedRun {
    fn mixtures(&self, seq: &Sequence) -> Result<Vec<Vec<MixtureComponent>>, EvalError> {
        let frames = self.model.mixture_sequence(seq).map_err(nn_error)?;
        Ok(frames
            .into_iter()
            .map(|f| {
                f.components
                    .iter()
                    .map(|c| MixtureComponent {
                        weight: c.weight,
                        mean: c.mean.position(),
                        sigma: c.sigma_translation_m,
                    })
                    .collect()
            })
            .collect())
    }
}

/// Table columns, in the paper's order.
pub const SCORE_FOREST: &str = "SCoRe Forest";
/// PoseNet column.
pub const POSENET: &str = "PoseNet";
/// Bayesian PoseNet column.
pub const BAYESIAN_POSENET: &str = "Bayesian PoseNet";
/// Smoothing baseline column.
pub const SMOOTHING: &str = "Smoothing baseline";
/// VidLoc column.
pub const VIDLOC: &str = "VidLoc";
/// VidLoc with the mixture-density head.
pub const VIDLOC_MIXTURE: &str = "VidLoc (mixture)";
const ORDER: [&str; 6] = [
    SCORE_FOREST,
    POSENET,
    BAYESIAN_POSENET,
    SMOOTHING,
    VIDLOC,
    VIDLOC_MIXTURE,
];

/// Everything evaluated on one scene.
pub struct SceneEvaluation {
    /// Scene name and sizes.
    pub info: SceneInfo,
    /// Results per method, in table order.
    pub methods: Vec<MethodResult>,
    /// The smoothing baseline's λ search, and on which sequences it was made.
    pub smoothing: Option<(LambdaSearch, Vec<String>, bool)>,
    /// Per-frame mixtures of the mixture-density run.
    pub mixtures: Option<Vec<FrameMixture>>,
    /// The σ scale fitted on the mixture run's held-out (or training) sequences, see
    /// [`fit_sigma_scale`], and their names.
    pub sigma_scale: Option<(f64, Vec<String>)>,
    /// Bayesian PoseNet's per-frame translation variance.
    pub bayesian_spread: Vec<(String, Vec<McEstimate>)>,
}

/// Evaluate `runs` (plus already computed `extra` methods) on the test split of `dataset`.
pub fn evaluate_scene(
    dataset: &Dataset,
    runs: &[LoadedRun],
    extra: Vec<MethodResult>,
    options: &EvalOptions,
) -> anyhow::Result<SceneEvaluation> {
    let mut methods = extra;
    let mut smoothing = None;
    let mut mixture_frames = None;
    let mut sigma_scale = None;
    let mut bayesian_spread = Vec::new();
    let pb = bar(runs.len() as u64, "evaluating runs");
    for run in runs {
        pb.set_message(format!("{} on {}", run.method_name(), dataset.name));
        let ctx = || format!("evaluating {} on {}", run.dir.display(), dataset.name);
        let window = if run.model.is_sequence_model() {
            options.window
        } else {
            None
        };
        let own = regress(run.method_name(), run, dataset, Split::Test, window).with_context(ctx)?;
        match run.kind() {
            ModelKind::PoseNet => {
                if options.mc_samples > 0 {
                    pb.set_message(format!("{BAYESIAN_POSENET} ({} samples)", options.mc_samples));
                    let (b, spread) =
                        bayesian(BAYESIAN_POSENET, run, dataset, options.mc_samples, options.seed)
                            .with_context(ctx)?;
                    methods.push(b);
                    bayesian_spread = spread;
                }
                pb.set_message(SMOOTHING.to_string());
                let frames = run.selection(dataset)?;
                let selection = frames
                    .sequences
                    .iter()
                    .map(|s| {
                        let est: Vec<_> = run.predict(s, None)?.into_iter().map(Some).collect();
                        vidloc_eval::sequence_result(s, &est)
                    })
                    .collect::<Result<Vec<SequenceResult>, EvalError>>()
                    .with_context(ctx)?;
                let (smoothed, search) =
                    smoothing_baseline(SMOOTHING, &own, &selection, &default_lambda_grid())
                        .with_context(ctx)?;
                methods.push(smoothed);
                smoothing = Some((search, frames.labels, frames.held_out));
            }
            ModelKind::VidLoc => {}
            ModelKind::VidLocMdn => {
                mixture_frames = Some(mixtures(run, dataset).with_context(ctx)?);
                let frames = run.selection(dataset)?;
                let held = mixtures_of(run, &frames.sequences).with_context(ctx)?;
                let scale = fit_sigma_scale(&held).with_context(ctx)?;
                sigma_scale = Some((scale, frames.labels));
            }
        }
        methods.push(own);
        pb.inc(1);
    }
    pb.finish_and_clear();
    dedup_names(&mut methods);
    methods.sort_by_key(|m| ORDER.iter().position(|o| *o == m.method).unwrap_or(ORDER.len()));
    Ok(SceneEvaluation {
        info: scene_info(dataset),
        methods,
        smoothing,
        mixtures: mixture_frames,
        sigma_scale,
        bayesian_spread,
    })
}

/// Make method names unique (two runs of one kind): `VidLoc`, `VidLoc #2`, ...
fn dedup_names(methods: &mut [MethodResult]) {
    for i in 1..methods.len() {
        let mut k = 1;
        let base = methods[i].method.clone();
        while methods[..i].iter().any(|m| m.method == methods[i].method) {
            k += 1;
            methods[i].method = format!("{base} #{k}");
        }
    }
}

/// A method's results from TUM logs `dir/<sequence>.txt`, matched to frames by timestamp.
pub fn read_pose_logs(name: &str, dir: &Path, dataset: &Dataset) -> anyhow::Result<MethodResult> {
    Ok(method_result(name, dataset, Split::Test, |seq| {
        let path = dir.join(format!("{}.txt", slug(&seq.name)));
        let log = read_tum(&path)?;
        Ok::<_, EvalError>(
            seq.frames
                .iter()
                .map(|f| {
                    log.iter()
                        .find(|(t, _)| (t - f.timestamp).abs() < 5e-4)
                        .map(|(_, p)| *p)
                })
                .collect(),
        )
    })?)
}

/// Write one scene's outputs into `dir` and describe them in `report` (figure paths relative
/// to `report_root`).
pub fn write_scene(
    dir: &Path,
    report_root: &Path,
    scene: &SceneEvaluation,
    report: &mut Report,
    style: &PlotStyle,
) -> anyhow::Result<Vec<(String, Calibration)>> {
    let outputs = write_scene_outputs(dir, &scene.methods, style)?;
    let rel = |p: &Path| {
        dir.join(p)
            .strip_prefix(report_root)
            .map(Path::to_path_buf)
            .unwrap_or_else(|_| dir.join(p))
    };
    report.heading(&format!("Scene {}", scene.info.name));
    if let Some((search, seqs, held_out)) = &scene.smoothing {
        let text = serde_json::to_string_pretty(search).context("serialising the λ search")?;
        write_string_atomic(&dir.join("smoothing_lambda.json"), &(text + "\n"))?;
        report.paragraph(&format!(
            "Smoothing baseline: λ chosen on PoseNet's predictions for {} ({}) from {} grid values: \
             λ_translation = {:.3e}, λ_rotation = {:.3e} (median error there {:.3} m).",
            seqs.join(", "),
            if *held_out {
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
        ));
    }
    if !scene.bayesian_spread.is_empty() {
        let mut csv = String::from("sequence,frame,var_x_m2,var_y_m2,var_z_m2,rotation_std_deg\n");
        for (seq, est) in &scene.bayesian_spread {
            for (i, e) in est.iter().enumerate() {
                let v = e.translation_var;
                let r = e.rotation_std_deg.map_or(String::new(), |r| format!("{r:.4}"));
                csv += &format!("{seq},{i},{:.6e},{:.6e},{:.6e},{r}\n", v[0], v[1], v[2]);
            }
        }
        write_string_atomic(&dir.join("bayesian_variance.csv"), &csv)?;
    }
    for (p, caption) in &outputs.plots {
        report.image(&rel(p), caption);
    }
    let mut cals = Vec::new();
    if let Some(frames) = &scene.mixtures {
        let udir = dir.join("uncertainty");
        write_mixtures_json(&udir.join("mixtures.json"), frames)?;
        write_mixtures_csv(&udir.join("mixtures.csv"), frames)?;
        let c = calibration(frames)?;
        let text = serde_json::to_string_pretty(&c).context("serialising the calibration")?;
        write_string_atomic(&udir.join("calibration.json"), &(text + "\n"))?;
        report.paragraph(&format!(
            "Uncertainty of {VIDLOC_MIXTURE} (camera position, test split):"
        ));
        report.paragraph(&calibration_markdown(&c));
        cals.push((scene.info.name.clone(), c));
        if let Some((scale, fitted_on)) = &scene.sigma_scale {
            let scaled = calibration(&scale_sigmas(frames, *scale))?;
            let json = serde_json::json!({
                "sigma_scale": scale,
                "fitted_on": fitted_on,
                "calibration": scaled,
            });
            let text = serde_json::to_string_pretty(&json).context("serialising the calibration")?;
            write_string_atomic(&udir.join("calibration_scaled.json"), &(text + "\n"))?;
            let label = format!(
                "{}, every σ × {scale:.2}, the factor that puts 68.3 % of {} inside the 1σ ball",
                scene.info.name,
                fitted_on.join(", ")
            );
            report.paragraph(&format!(
                "Recalibrated ({label}; never fitted on the test split):"
            ));
            report.paragraph(&calibration_markdown(&scaled));
            cals.push((label, scaled));
        }
        let mut seqs: Vec<&str> = frames.iter().map(|f| f.sequence.as_str()).collect();
        seqs.dedup();
        for seq in seqs {
            let fs: Vec<FrameMixture> = frames.iter().filter(|f| f.sequence == seq).cloned().collect();
            let axis = widest_axis(&fs);
            let p = udir.join(format!("density_{}_{}.png", slug(seq), ["x", "y", "z"][axis]));
            plot_density(&p, &fs, axis, style)?;
            let caption = format!(
                "{seq}: predicted density of {} over time, ground truth in red",
                ["x", "y", "z"][axis]
            );
            report.image(p.strip_prefix(report_root).unwrap_or(&p), &caption);
        }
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

/// Write every scene (in `out/<scene>/`), then `metrics.json` and `table.md` over all of them;
/// returns the calibrations and the table.
pub fn write_all(
    out: &Path,
    scenes: &[SceneEvaluation],
    report: &mut Report,
    style: &PlotStyle,
) -> anyhow::Result<(Vec<(String, Calibration)>, String)> {
    let mut columns: Vec<String> = Vec::new();
    for s in scenes {
        for m in &s.methods {
            if !columns.contains(&m.method) {
                columns.push(m.method.clone());
            }
        }
    }
    columns.sort_by_key(|m| ORDER.iter().position(|o| o == m).unwrap_or(ORDER.len()));
    let pairs: Vec<(SceneInfo, Vec<MethodResult>)> = scenes
        .iter()
        .map(|s| (s.info.clone(), s.methods.clone()))
        .collect();
    let (_, table) = write_summary(out, &pairs, &columns)?;
    report.heading("Results (median translation and rotation error on the test split)");
    report.paragraph(&table);
    let mut cals = Vec::new();
    for s in scenes {
        cals.extend(write_scene(&out.join(slug(&s.info.name)), out, s, report, style)?);
    }
    Ok((cals, table))
}
