//! One scene of the demo: render, train (with the forest running beside the training on scenes
//! with depth), choose the window, evaluate, study (window lengths; the outdoor trajectory
//! figures).

use std::collections::BTreeSet;
use std::path::Path;
use std::time::Instant;

use vidloc_data::progress::bar;
use vidloc_data::{Dataset, Split};
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{
    EvalOptions, SceneEvaluation, TrainedRun, WindowStudy, choose_window, evaluate_scene, posenet_reference,
    trajectory_claims, window_length_study,
};
use vidloc_eval::trajectories::{TrajectorySpec, TrajectoryStudy, trajectory_study};
use vidloc_eval::{EvalError, MethodResult, slug};
use vidloc_forest::dataset::temporal::{localize_split_temporal, training_motion_prior};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_nn::Device;
use vidloc_nn::config::{ModelKind, TrainConfig, ValidationRule};
use vidloc_nn::train::TrainOptions;
use vidloc_synth::aliasing::twin_view;
use vidloc_synth::{Camera, Preset, Renderer, SceneChoice};

use super::Timings;
use super::background::background_pool;
use super::plan::Plan;
use crate::eval::open_dataset;
use crate::forest::forest_method_result;
use crate::forest::temporal::{temporal_method_result, winners_method_result};
use crate::{AppError, LoadedRun};

/// What a scene adds to the report besides its evaluation.
pub(crate) struct SceneExtras {
    pub(crate) scene: SceneChoice,
    /// Sizes of the scene, one line.
    pub(crate) size_note: String,
    /// How VidLoc's window was chosen (when a VidLoc run was trained).
    pub(crate) window_note: Option<String>,
    /// The window-length study (when the plan asks for one and a VidLoc run was trained).
    pub(crate) study: Option<WindowStudy>,
    /// The trajectory figures (when the plan asks for them and a VidLoc run was trained) and
    /// the outdoor claims checked on them.
    pub(crate) trajectories: Option<(TrajectoryStudy, Vec<String>)>,
}

/// The demo validates on its last `walks` training walks, held out whole (`data.validation =
/// "sequence:NAME,…"`) rather than on the default 10 % tails: VidLoc's window is chosen among
/// lengths up to 200 frames, which only whole walks can tell apart, and one walk alone is a
/// noisy judge of it (see `validation_walks` in `configs/demo/full.toml`).
fn held_out_walks(dataset: &Dataset, walks: usize) -> Result<ValidationRule, AppError> {
    let mut names: Vec<String> = dataset.sequences(Split::Train).map(|s| s.name.clone()).collect();
    names.sort();
    if names.is_empty() || walks == 0 {
        return Err(AppError::Eval(EvalError::Invalid(format!(
            "{}: {}",
            dataset.root.display(),
            if walks == 0 {
                "train.validation_walks must be at least 1"
            } else {
                "the rendered scene has no training sequences"
            }
        ))));
    }
    let held = names.split_off(names.len().saturating_sub(walks));
    Ok(ValidationRule::Sequences(held))
}

/// Where a scene's trajectory figures go, under its output directory.
const TRAJECTORIES_DIR: &str = "trajectories";

fn kind_dir(kind: ModelKind) -> &'static str {
    match kind {
        ModelKind::PoseNet => "posenet",
        ModelKind::VidLoc => "vidloc",
        ModelKind::VidLocMdn => "vidloc-mdn",
    }
}

pub(crate) fn run_scene(
    scene: SceneChoice,
    plan: &Plan,
    seed: u64,
    out: &Path,
    device: &Device,
    timings: &mut Timings,
) -> Result<(SceneEvaluation, SceneExtras), AppError> {
    let name = scene.name();
    let mut size_note = format!(
        "{name}: {} sequences of {} frames, PoseNet {} epochs, VidLoc {} epochs on clips of {} frames \
         every {} frames, the last {} training sequence(s) held out",
        plan.synth.sequences,
        plan.synth.frames,
        plan.train.posenet_epochs,
        plan.train.vidloc_epochs,
        plan.clip.length,
        plan.clip.stride,
        plan.train.validation_walks
    );
    if !scene.has_depth() {
        let lengths: Vec<String> = match plan.clip.train_lengths.as_slice() {
            [] => vec![plan.clip.length.to_string()],
            several => several.iter().map(usize::to_string).collect(),
        };
        size_note += &format!(
            " (outdoor route in the Oxford RobotCar layout at {} Hz, read through the RobotCar reader; \
             VidLoc clips of {} frames; no depth, so no SCoRe Forest)",
            plan.synth.frame_rate_hz,
            lengths.join("/")
        );
    }
    let data_dir = out.join("data").join(name);
    timings.time(format!("render {name}"), || render(scene, plan, seed, &data_dir))?;
    let dataset = open_dataset(&data_dir)?;
    let runs_dir = out.join("runs").join(name);
    let mut runs = Vec::new();
    // The SCoRe Forest regresses scene coordinates from depth: only scenes with depth have it.
    // It needs none of the networks, so it runs beside their training, on a pool at the lowest
    // priority that takes the cores' idle time (see `background`).
    let pool = scene
        .has_depth()
        .then(background_pool)
        .transpose()
        .map_err(AppError::ThreadPool)?;
    let forest = std::thread::scope(|s| -> Result<Vec<MethodResult>, AppError> {
        let forest_job = pool.as_ref().map(|pool| {
            let dataset = &dataset;
            s.spawn(move || {
                let started = Instant::now();
                let result = pool.install(|| score_forest(dataset, plan, seed));
                (result, started.elapsed().as_secs_f64())
            })
        });
        let trained = (|| {
            for (kind, epochs) in plan.models() {
                let run_dir = runs_dir.join(kind_dir(kind));
                let posenet_run = runs_dir.join(kind_dir(ModelKind::PoseNet));
                let mut config = plan.train_config(kind, epochs, &data_dir, &posenet_run, seed);
                config.data.validation = held_out_walks(&dataset, plan.train.validation_walks)?;
                timings.time(format!("train {} on {name}", kind_dir(kind)), || {
                    train_run(config, &run_dir, device)
                })?;
                runs.push(LoadedRun::load(&run_dir, device)?);
            }
            Ok::<(), AppError>(())
        })();
        let forest = forest_job.map(|job| {
            let (result, seconds) = job
                .join()
                .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
            timings.record(
                format!("SCoRe Forest on {name} (beside the training, at the lowest priority)"),
                seconds,
            );
            result
        });
        // A training failure is reported first: the forest's result is then not needed.
        trained?;
        Ok(forest.transpose()?.into_iter().flatten().collect())
    })?;
    let vidloc = runs.iter().find(|r| r.model_kind() == ModelKind::VidLoc);
    let mut options = EvalOptions {
        mc_samples: plan.eval.mc_samples,
        seed,
        window: None,
    };
    let mut window_note = None;
    if let Some(vidloc) = vidloc {
        let choice = choose_window(vidloc, &dataset, &plan.eval.windows)?;
        window_note = Some(format!("{name}: {}", choice.note()));
        options.window = Some(choice.window);
    }
    let mut evaluation = timings.time(format!("evaluate {name}"), || {
        Ok(evaluate_scene(&dataset, &runs, forest, &options)?)
    })?;
    if scene == SceneChoice::Indoor(Preset::Aliased) {
        evaluation.ambiguous_frames = Some(twin_room_frames(Preset::Aliased, plan, &dataset)?);
    }
    let mut study = None;
    if let Some(vidloc) = vidloc.filter(|_| !plan.eval.study_windows.is_empty()) {
        let dir = out.join(slug(name));
        study = Some(timings.time(format!("window lengths on {name}"), || {
            Ok(window_length_study(
                vidloc,
                &dataset,
                &plan.eval.study_windows,
                posenet_reference(&evaluation).as_ref(),
                &dir,
                &PlotStyle::detect(),
            )?)
        })?);
    }
    let mut trajectories = None;
    if let (Some(vidloc), Some(&longest)) = (vidloc, plan.eval.trajectories.iter().max()) {
        let spec = TrajectorySpec {
            lengths: plan.eval.trajectories.clone(),
            distribution_at: longest,
        };
        let dir = out.join(slug(name)).join(TRAJECTORIES_DIR);
        let study = timings.time(format!("trajectories on {name}"), || {
            Ok(trajectory_study(
                vidloc.kind().method_name(),
                vidloc,
                &dataset,
                &spec,
                &dir,
                &PlotStyle::detect(),
                |_| {},
            )?)
        })?;
        let claims = trajectory_claims(&evaluation, &study.rows);
        trajectories = Some((study, claims));
    }
    let extras = SceneExtras {
        scene,
        size_note,
        window_note,
        study,
        trajectories,
    };
    Ok((evaluation, extras))
}

fn render(scene: SceneChoice, plan: &Plan, seed: u64, dir: &Path) -> Result<(), AppError> {
    let options = plan.synth_options(seed);
    let pb = bar(
        (options.sequences * options.frames) as u64,
        &format!("rendering {scene}"),
    );
    scene
        .render(&options, dir, &|| pb.inc(1))
        .map_err(|source| AppError::Synth {
            scene: scene.name().to_string(),
            dir: dir.to_path_buf(),
            source,
        })?;
    pb.finish_and_clear();
    Ok(())
}

/// Train one run into `run_dir`, replacing a previous demo's run there.
fn train_run(config: TrainConfig, run_dir: &Path, device: &Device) -> Result<(), AppError> {
    if run_dir.join("config.toml").is_file() {
        std::fs::remove_dir_all(run_dir).map_err(|e| AppError::io(run_dir, e))?;
    }
    let options = TrainOptions {
        run_dir: run_dir.to_path_buf(),
        resume: false,
        progress: true,
        cache_dir: None,
        stop: None,
    };
    crate::train::train_run(config, &options, device)?;
    Ok(())
}

/// The SCoRe Forest trained on the training split and localizing the test split; with
/// `plan.forest.temporal` also the temporal forest, from the same pass (its RANSAC winners are
/// the plain forest's poses).
fn score_forest(dataset: &Dataset, plan: &Plan, seed: u64) -> Result<Vec<MethodResult>, AppError> {
    let config = plan.forest_config(seed);
    let forest_error = |step| move |source| AppError::Forest { step, source };
    let forest = train_on_dataset(dataset, &config).map_err(forest_error("training"))?;
    let localize = plan.localize_config();
    if !plan.forest.temporal {
        let estimates = localize_split(&forest, dataset, Split::Test, &localize, seed)
            .map_err(forest_error("localizing with"))?;
        return Ok(vec![forest_method_result(dataset, Split::Test, &estimates)?]);
    }
    let prior = training_motion_prior(dataset).map_err(forest_error("localizing with"))?;
    let temporal = &plan.forest.temporal_model;
    let sequences = localize_split_temporal(&forest, dataset, Split::Test, &localize, temporal, &prior, seed)
        .map_err(forest_error("localizing with"))?;
    Ok(vec![
        winners_method_result(dataset, Split::Test, &sequences)?,
        temporal_method_result(dataset, Split::Test, &sequences)?,
    ])
}

/// Test frames of the aliased scene whose view shows only a twin room (the same image exists in
/// the other twin), as (sequence, frame index).
fn twin_room_frames(
    preset: Preset,
    plan: &Plan,
    dataset: &Dataset,
) -> Result<BTreeSet<(String, usize)>, AppError> {
    aliased_twin_frames(dataset, plan.synth.width, plan.synth.height).map_err(|source| AppError::Synth {
        scene: preset.name().to_string(),
        dir: dataset.root.clone(),
        source,
    })
}

/// The test frames of `dataset` — the aliased preset rendered at `width`×`height` — whose view
/// shows only a twin room (the same image exists in the other twin), as (sequence, frame index):
/// the demo's twin-room split, also for the examples that analyse one scene.
pub fn aliased_twin_frames(
    dataset: &Dataset,
    width: u32,
    height: u32,
) -> Result<BTreeSet<(String, usize)>, vidloc_synth::SynthError> {
    let spec = Preset::Aliased.build();
    let renderer = Renderer::new(&spec.scene, Camera::seven_scenes(width, height)?);
    Ok(dataset
        .frames(Split::Test)
        .filter(|f| twin_view(&renderer, &f.pose).is_some())
        .map(|f| (f.sequence.clone(), f.index))
        .collect())
}
