//! Evaluating the runs of one scene: the methods each run yields, in table order.

use std::collections::BTreeSet;
use std::path::Path;

use vidloc_data::progress::bar;
use vidloc_data::{Dataset, Split};

use super::names::{BAYESIAN_POSENET, SMOOTHING, dedup_names, rank, with_input};
use super::run::{RunKind, TrainedRun};
use crate::bayesian::McEstimate;
use crate::pipeline::{bayesian, mixtures, mixtures_of, regress, smoothing_baseline};
use crate::smoothing::{LambdaSearch, default_lambda_grid};
use crate::tum::read_tum;
use crate::uncertainty::{FrameMixture, fit_sigma_scale};
use crate::{EvalError, MethodResult, SceneInfo, SequenceResult, method_result, scene_info, slug};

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

/// The smoothing baseline's λ search and where it was made.
#[derive(Debug, Clone)]
pub struct SmoothingChoice {
    /// The search over the λ grid.
    pub search: LambdaSearch,
    /// The sequences it was made on.
    pub sequences: Vec<String>,
    /// Whether they were held out from training (else: the training split).
    pub held_out: bool,
}

/// Everything evaluated on one scene.
pub struct SceneEvaluation {
    /// Scene name and sizes.
    pub info: SceneInfo,
    /// Results per method, in table order.
    pub methods: Vec<MethodResult>,
    /// The smoothing baseline's λ choice.
    pub smoothing: Option<SmoothingChoice>,
    /// Per-frame mixtures of the mixture-density run.
    pub mixtures: Option<Vec<FrameMixture>>,
    /// The σ scale fitted on the mixture run's held-out (or training) sequences, see
    /// [`fit_sigma_scale`], and their names.
    pub sigma_scale: Option<(f64, Vec<String>)>,
    /// Bayesian PoseNet's per-frame translation variance.
    pub bayesian_spread: Vec<(String, Vec<McEstimate>)>,
    /// Test frames (sequence, frame index) that a single image cannot place, e.g. views of only
    /// one of two identical rooms, when the caller knows them; `metrics.json` then splits every
    /// method's metrics by them ([`crate::AmbiguitySplit`]).
    pub ambiguous_frames: Option<BTreeSet<(String, usize)>>,
}

/// Evaluate `runs` (plus already computed `extra` methods, e.g. from [`read_pose_logs`]) on the
/// test split of `dataset`.
pub fn evaluate_scene<R: TrainedRun>(
    dataset: &Dataset,
    runs: &[R],
    extra: Vec<MethodResult>,
    options: &EvalOptions,
) -> Result<SceneEvaluation, EvalError> {
    let mut scene = SceneEvaluation {
        info: scene_info(dataset),
        methods: extra,
        smoothing: None,
        mixtures: None,
        sigma_scale: None,
        bayesian_spread: Vec::new(),
        ambiguous_frames: None,
    };
    let pb = bar(runs.len() as u64, "evaluating runs");
    for run in runs {
        pb.set_message(format!("{} on {}", run.kind().method_name(), dataset.name));
        evaluate_run(dataset, run, options, &mut scene, &|m| pb.set_message(m)).map_err(|e| {
            EvalError::Run {
                run: run.dir().to_path_buf(),
                dataset: dataset.name.clone(),
                source: Box::new(e),
            }
        })?;
        pb.inc(1);
    }
    pb.finish_and_clear();
    dedup_names(&mut scene.methods);
    scene.methods.sort_by_key(|m| rank(&m.method));
    Ok(scene)
}

/// The methods of one run, added to `scene`.
fn evaluate_run<R: TrainedRun>(
    dataset: &Dataset,
    run: &R,
    options: &EvalOptions,
    scene: &mut SceneEvaluation,
    status: &dyn Fn(String),
) -> Result<(), EvalError> {
    let kind = run.kind();
    let window = if kind.is_sequence() { options.window } else { None };
    let name = |base: &str| with_input(base, run.input());
    let own = regress(&name(kind.method_name()), run, dataset, Split::Test, window)?;
    match kind {
        RunKind::PoseNet => {
            if options.mc_samples > 0 {
                status(format!("{BAYESIAN_POSENET} ({} samples)", options.mc_samples));
                let (b, spread) = bayesian(
                    &name(BAYESIAN_POSENET),
                    run,
                    dataset,
                    options.mc_samples,
                    options.seed,
                )?;
                scene.methods.push(b);
                scene.bayesian_spread = spread;
            }
            status(SMOOTHING.to_string());
            let frames = run.selection(dataset)?;
            let selection = frames
                .sequences
                .iter()
                .map(|s| {
                    let est: Vec<_> = run.predict(s, None)?.into_iter().map(Some).collect();
                    crate::sequence_result(s, &est)
                })
                .collect::<Result<Vec<SequenceResult>, EvalError>>()?;
            let (smoothed, search) =
                smoothing_baseline(&name(SMOOTHING), &own, &selection, &default_lambda_grid())?;
            scene.methods.push(smoothed);
            scene.smoothing = Some(SmoothingChoice {
                search,
                sequences: frames.labels,
                held_out: frames.held_out,
            });
        }
        RunKind::VidLoc => {}
        RunKind::VidLocMixture => {
            scene.mixtures = Some(mixtures(run, dataset)?);
            let frames = run.selection(dataset)?;
            let held = mixtures_of(run, &frames.sequences)?;
            let scale = fit_sigma_scale(&held)?;
            scene.sigma_scale = Some((scale, frames.labels));
        }
    }
    scene.methods.push(own);
    Ok(())
}

/// The name of [`mean_pose_baseline`] in tables.
pub const MEAN_POSE: &str = "Mean pose";

/// The trivial baseline every learned method must beat: the mean training pose (mean camera
/// position, eigenvector mean of the orientations) for every test frame. A method no better than
/// it has learned nothing of the scene.
pub fn mean_pose_baseline(dataset: &Dataset) -> Result<MethodResult, EvalError> {
    let poses: Vec<vidloc_geometry::CamToWorld> = dataset.frames(Split::Train).map(|f| f.pose).collect();
    let positions: Vec<_> = poses.iter().map(vidloc_geometry::CamToWorld::position).collect();
    let rotations: Vec<_> = poses
        .iter()
        .map(vidloc_geometry::CamToWorld::orientation)
        .collect();
    let mean = vidloc_geometry::mean_translation(&positions)
        .zip(vidloc_geometry::mean_quaternion(&rotations))
        .map(|(t, q)| vidloc_geometry::CamToWorld(vidloc_geometry::Pose::new(q, t)))
        .ok_or_else(|| {
            EvalError::Invalid(format!("{}: no training frames for the mean pose", dataset.name))
        })?;
    method_result(MEAN_POSE, dataset, Split::Test, |seq| {
        Ok::<_, EvalError>(vec![Some(mean); seq.frames.len()])
    })
}

/// A method's results from TUM logs `dir/<sequence>.txt`, matched to the test frames by
/// timestamp (within 0.5 ms); frames missing from a log count as "no estimate".
pub fn read_pose_logs(name: &str, dir: &Path, dataset: &Dataset) -> Result<MethodResult, EvalError> {
    method_result(name, dataset, Split::Test, |seq| {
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
    })
}
