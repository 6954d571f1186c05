//! `vidloc demo`: the whole paper in one command, with no data to download. It renders the two
//! built-in synthetic scenes (a distinctive `room` and the perceptually `aliased` chain of rooms
//! with identical twins), trains PoseNet, VidLoc and VidLoc with the mixture-density head on
//! each, trains and runs the SCoRe Forest, evaluates every method of the paper's Table 1 —
//! PoseNet, Bayesian PoseNet, the smoothing baseline, VidLoc, SCoRe Forest — runs the
//! window-length study and the uncertainty calibration on the aliased scene, prints the table
//! and writes `report.md` with every figure next to it.
//!
//! Layout under `--out`: `data/<scene>/` (rendered datasets), `runs/<scene>/<model>/` (training
//! runs), `<scene>/` (per-scene outputs, see `vidloc eval`), `metrics.json`, `table.md`,
//! `report.md`. A second demo in the same directory replaces what the first wrote there.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use vidloc_data::{Dataset, Split};
use vidloc_eval::pipeline::PoseRegressor;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::window::window_markdown;
use vidloc_eval::{MethodMetrics, MethodResult, Report, WindowRow, method_result, slug};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_forest::{ForestConfig, LocalizeConfig, TreeConfig};
use vidloc_geometry::{frame_error, median};
use vidloc_nn::config::{LrSchedule, ModelKind, TrainConfig, ValidationRule};
use vidloc_nn::train::{TrainOptions, train};
use vidloc_synth::aliasing::twin_view;
use vidloc_synth::{Camera, Preset, Renderer, SynthOptions, render_scene};

use super::device::DeviceArgs;
use super::eval::{
    EvalOptions, LoadedRun, POSENET, SCORE_FOREST, SMOOTHING, SceneEvaluation, VIDLOC, bar, evaluate_scene,
    write_all,
};
use super::experiment::window_length_study;

/// Render the synthetic scenes, train PoseNet/VidLoc/mixture VidLoc and the SCoRe Forest,
/// evaluate every method and write report.md (the README's main command).
#[derive(Args)]
pub struct DemoArgs {
    /// Output directory (datasets, runs, figures, metrics.json, table.md, report.md).
    #[arg(long, default_value = "out/demo")]
    out: PathBuf,
    /// A smaller, faster demo (about two minutes on two cores) for smoke tests: fewer and
    /// shorter sequences, smaller images, fewer epochs. Its numbers are not the paper's claims.
    #[arg(long)]
    quick: bool,
    /// Seed of scene rendering, training and evaluation.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Scenes to run, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "room,aliased", value_parser = ["room", "aliased"])]
    scenes: Vec<String>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Sizes of one demo run.
#[derive(Debug, Clone)]
struct Plan {
    synth: SynthOptions,
    resize: u32,
    crop: [u32; 2],
    /// Cells the backbone's feature map is pooled to (see `model.feature_grid`).
    feature_grid: [usize; 2],
    clip_length: usize,
    clip_stride: usize,
    /// Step between the frames of a VidLoc clip (a clip spans `(length − 1)·skip + 1` frames).
    clip_skip: usize,
    /// VidLoc heads train on features of the frozen PoseNet backbone (see
    /// `vidloc_nn::train::features`): many cheap steps over long clips, where end-to-end
    /// training on two CPU cores gets a few hundred steps and never learns the temporal context.
    /// Cached views per frame (centre crop + augmented ones) and dropout on those features.
    feature_views: usize,
    feature_dropout: f64,
    /// Candidate VidLoc windows at evaluation; the one with the lowest median error on the
    /// held-out training sequence is used (never chosen on the test split).
    eval_windows: Vec<usize>,
    epochs: [(ModelKind, usize); 3],
    /// Frames per PoseNet step and clips per VidLoc head step.
    posenet_batch: usize,
    clip_batch: usize,
    learning_rate: f64,
    alpha_rotation: f64,
    mc_samples: usize,
    forest: ForestConfig,
    localize: LocalizeConfig,
    window_lengths: Vec<usize>,
}

impl Plan {
    fn new(quick: bool, seed: u64) -> Plan {
        // Sized for about 8 minutes on two cores (2 minutes with --quick). Frames are 0.1 s apart
        // (10 Hz): the walk is at about 0.3 m/s, and at 30 Hz consecutive frames are near
        // duplicates that cost training time without showing anything new, while each walk
        // would cover a third of the ground.
        let synth = SynthOptions {
            seed,
            sequences: if quick { 3 } else { 9 },
            frames: if quick { 60 } else { 400 },
            width: 64,
            height: 48,
            frame_rate_hz: 10.0,
            sensor_noise: true,
            force: true,
        };
        let forest = ForestConfig {
            trees: if quick { 2 } else { 3 },
            frames_per_tree: if quick { 40 } else { 120 },
            pixels_per_frame: if quick { 300 } else { 600 },
            tree: TreeConfig {
                max_depth: if quick { 10 } else { 14 },
                ..TreeConfig::default()
            },
            seed,
        };
        let localize = LocalizeConfig {
            pixels: if quick { 300 } else { 500 },
            ..LocalizeConfig::default()
        };
        let epochs = if quick { 2 } else { 6 };
        let clip_epochs = if quick { 2 } else { 6 };
        Plan {
            synth,
            // The whole 64×48 frame: a random crop of it would shift the view by up to 15°
            // while the label stays the same.
            resize: 48,
            crop: [64, 48],
            feature_grid: [2, 2],
            clip_length: if quick { 10 } else { 100 },
            clip_stride: if quick { 5 } else { 10 },
            clip_skip: 1,
            feature_views: if quick { 1 } else { 3 },
            feature_dropout: 0.0,
            eval_windows: if quick {
                vec![10, 20]
            } else {
                vec![10, 20, 50, 100, 200]
            },
            epochs: [
                (ModelKind::PoseNet, epochs),
                (ModelKind::VidLoc, clip_epochs),
                (ModelKind::VidLocMdn, clip_epochs),
            ],
            posenet_batch: 32,
            // Small batches of clips: the heads need many steps more than large batches.
            clip_batch: 4,
            learning_rate: 1e-3,
            alpha_rotation: 10.0,
            mc_samples: if quick { 4 } else { 8 },
            forest,
            localize,
            window_lengths: vec![1, 2, 5, 10, 20, 50, 100, 200],
        }
    }

    /// The plan for one scene. The aliased scene is 21 m long and a walk starts in a random room:
    /// with few sequences a test walk goes through rooms that few training walks visited, and the
    /// VidLoc head sees too few passages between the twin rooms and their neighbours to learn
    /// which twin it is in. It therefore gets 24 longer sequences (16 for training, one of them
    /// held out), with fewer PoseNet epochs to keep the cost.
    fn for_scene(&self, preset: Preset, quick: bool) -> Plan {
        let mut p = self.clone();
        // The room: with nine sequences the VidLoc head had 150 training clips and did worse than
        // PoseNet; eighteen shorter walks give it twice the passages at the same cost per epoch.
        if preset == Preset::Room && !quick {
            p.synth.sequences = 18;
            p.synth.frames = 300;
        }
        if preset == Preset::Aliased && !quick {
            p.synth.sequences = 24;
            p.synth.frames = 600;
            for (kind, epochs) in &mut p.epochs {
                match kind {
                    ModelKind::PoseNet => *epochs = 4,
                    // Only the uncertainty experiment reads the mixture head: fewer epochs keep
                    // the demo within its time budget.
                    ModelKind::VidLocMdn => *epochs = 4,
                    ModelKind::VidLoc => {}
                }
            }
        }
        p
    }

    /// The mixture-density model is trained only where the uncertainty experiment is run (the
    /// aliased scene, as the paper's Stairs figure), to keep the demo within its time budget.
    fn trains(&self, kind: ModelKind, preset: Preset) -> bool {
        kind != ModelKind::VidLocMdn || preset == Preset::Aliased
    }

    /// The training config of `kind`; sequence models start from (and freeze) the backbone of
    /// the PoseNet run in `posenet_run`, which is trained first.
    fn train_config(
        &self,
        kind: ModelKind,
        epochs: usize,
        data: &Path,
        posenet_run: &Path,
        seed: u64,
    ) -> TrainConfig {
        let mut c = TrainConfig {
            seed,
            ..TrainConfig::default()
        };
        c.model.kind = kind;
        c.data.path = data.to_path_buf();
        c.data.resize = self.resize;
        c.data.crop = self.crop;
        c.clip.length = self.clip_length;
        c.clip.stride = self.clip_stride;
        c.clip.skip = self.clip_skip;
        c.model.feature_grid = self.feature_grid;
        c.augment.random_crop = false;
        c.train.lr_schedule = LrSchedule::Cosine;
        if kind == ModelKind::PoseNet {
            c.model.dropout = 0.2;
            c.train.batch_size = self.posenet_batch;
        } else {
            c.model.init_backbone_from = Some(posenet_run.to_path_buf());
            c.model.freeze_backbone = true;
            c.model.dropout = 0.1;
            c.train.feature_views = self.feature_views;
            c.train.feature_dropout = self.feature_dropout;
            c.train.batch_size = self.clip_batch;
        }
        c.train.epochs = epochs;
        c.train.learning_rate = self.learning_rate;
        // Translations are normalised by their training std here, so the paper's β ≈ 100 (for
        // metres) would leave the position error almost unweighted next to the quaternion's.
        c.train.alpha_rotation = self.alpha_rotation;
        c
    }
}

/// The demo validates on its last training walk, held out whole (`data.validation =
/// "sequence:NAME"`) rather than on the default 10 % tails: VidLoc's window is chosen among
/// lengths up to 200 frames, which only a whole walk can tell apart.
fn held_out_walk(dataset: &Dataset) -> anyhow::Result<ValidationRule> {
    let last = dataset
        .sequences(Split::Train)
        .map(|s| s.name.clone())
        .max()
        .context("the rendered scene has no training sequences")?;
    Ok(ValidationRule::Sequence(last))
}

fn kind_dir(kind: ModelKind) -> &'static str {
    match kind {
        ModelKind::PoseNet => "posenet",
        ModelKind::VidLoc => "vidloc",
        ModelKind::VidLocMdn => "vidloc-mdn",
    }
}

/// Wall-clock seconds of each step, for the report.
#[derive(Default)]
struct Timings(Vec<(String, f64)>);

impl Timings {
    fn time<T>(&mut self, what: String, f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
        let t = Instant::now();
        let r = f()?;
        self.0.push((what, t.elapsed().as_secs_f64()));
        Ok(r)
    }
}

/// Run `vidloc demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<ExitCode> {
    let start = Instant::now();
    let plan = Plan::new(args.quick, args.seed);
    let device = args.device.select()?.device;
    let out = &args.out;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut timings = Timings::default();
    let mut scenes: Vec<SceneEvaluation> = Vec::new();
    let mut window: Option<(Vec<WindowRow>, Vec<String>)> = None;
    let options = EvalOptions {
        mc_samples: plan.mc_samples,
        seed: args.seed,
        window: None,
    };
    let mut aliased_views = None;
    let mut window_notes = Vec::new();
    let mut sizes = Vec::new();
    for preset in Preset::ALL
        .into_iter()
        .filter(|p| args.scenes.iter().any(|s| s == p.name()))
    {
        let name = preset.name();
        let plan = plan.for_scene(preset, args.quick);
        sizes.push(format!(
            "{name}: {} sequences of {} frames, PoseNet {} epochs, VidLoc clips every {} frames",
            plan.synth.sequences, plan.synth.frames, plan.epochs[0].1, plan.clip_stride
        ));
        let data_dir = out.join("data").join(name);
        timings.time(format!("render {name}"), || render(preset, &plan, &data_dir))?;
        let dataset = Dataset::open(&data_dir)
            .with_context(|| format!("opening the rendered scene {}", data_dir.display()))?;
        let mut runs = Vec::new();
        for (kind, epochs) in plan.epochs.into_iter().filter(|(k, _)| plan.trains(*k, preset)) {
            let run_dir = out.join("runs").join(name).join(kind_dir(kind));
            let posenet_run = out.join("runs").join(name).join(kind_dir(ModelKind::PoseNet));
            let mut config = plan.train_config(kind, epochs, &data_dir, &posenet_run, args.seed);
            config.data.validation = held_out_walk(&dataset)?;
            timings.time(format!("train {} on {name}", kind_dir(kind)), || {
                train_run(config, &run_dir, &device)
            })?;
            runs.push(LoadedRun::load(&run_dir, &device)?);
        }
        let forest = timings.time(format!("SCoRe Forest on {name}"), || {
            score_forest(&dataset, &plan)
        })?;
        let scene_options = match runs.iter().find(|r| r.kind() == ModelKind::VidLoc) {
            Some(vidloc) => {
                let (best, note) = choose_window(vidloc, &dataset, &plan.eval_windows)?;
                window_notes.push(format!("{name}: {note}"));
                EvalOptions {
                    window: Some(best),
                    ..options
                }
            }
            None => options,
        };
        let scene = timings.time(format!("evaluate {name}"), || {
            evaluate_scene(&dataset, &runs, vec![forest], &scene_options)
        })?;
        if preset == Preset::Aliased {
            aliased_views = Some(twin_room_frames(preset, &plan, &dataset)?);
        }
        if preset == Preset::Aliased
            && let Some(vidloc) = runs.iter().find(|r| r.kind() == ModelKind::VidLoc)
        {
            let dir = out.join(slug(name));
            window = Some(timings.time(format!("window lengths on {name}"), || {
                window_length_study(vidloc, &dataset, &plan.window_lengths, &dir)
            })?);
        }
        scenes.push(scene);
    }
    let style = PlotStyle::detect();
    let mut report = Report::new("vidloc demo: VidLoc and its baselines on synthetic scenes");
    report.paragraph(&intro(&plan, args.quick));
    report.bullets(&sizes);
    report.paragraph("VidLoc's evaluation window, chosen on the held-out training sequence:");
    report.bullets(&window_notes);
    let (calibrations, table) = timings.time("write outputs".into(), || {
        write_all(out, &scenes, &mut report, &style)
    })?;
    let mut claims = claims(&scenes, window.as_ref().map(|w| &w.0));
    if let (Some(views), Some(aliased)) = (
        &aliased_views,
        scenes.iter().find(|s| s.info.name == Preset::Aliased.name()),
    ) {
        claims.extend(split_by_aliasing(aliased, views));
    }
    report.heading("The paper's claims on the aliased scene");
    report.bullets(&claims);
    if let Some((rows, notes)) = &window {
        report.heading("Window length (aliased scene, VidLoc)");
        report.paragraph(&window_markdown(rows));
        report.bullets(notes);
        report.image(
            Path::new("aliased/window_length.png"),
            "median translation error against window length T",
        );
    }
    report.heading("Timings (this machine)");
    let mut lines: Vec<String> = timings.0.iter().map(|(w, s)| format!("{w}: {s:.1} s")).collect();
    lines.push(format!("total: {:.1} s", start.elapsed().as_secs_f64()));
    report.bullets(&lines);
    report.write(&out.join("report.md"))?;

    println!("{table}");
    if let Some((rows, notes)) = &window {
        println!(
            "Window length study (aliased scene, VidLoc):\n{}",
            window_markdown(rows)
        );
        for n in notes {
            println!("note: {n}");
        }
    }
    for (scene, c) in &calibrations {
        println!(
            "Uncertainty calibration ({scene}):\n{}",
            vidloc_eval::uncertainty::calibration_markdown(c)
        );
    }
    for c in &claims {
        println!("- {c}");
    }
    println!(
        "report: {} ({:.0} s)",
        out.join("report.md").display(),
        start.elapsed().as_secs_f64()
    );
    Ok(ExitCode::SUCCESS)
}

fn intro(plan: &Plan, quick: bool) -> String {
    let s = &plan.synth;
    format!(
        "{}Two rendered scenes in the 7-Scenes layout: `room` (one distinctive room) and `aliased` \
         (five rooms in a row, two of them identical copies 8.5 m apart, so single frames there are \
         ambiguous). Frames are {}×{}; the last third of each scene's sequences is the \
         test split, and the last training sequence is held out from training for validation and \
         for choosing the smoothing λ and VidLoc's window. Frames are {} Hz. Networks: small CNN backbone on the whole {}×{} frame, its last \
         feature map pooled to {}×{} cells; VidLoc heads trained on the frozen PoseNet backbone's \
         features over clips of {} frames, evaluated with the window (of {:?} frames) that is best on the held-out \
         training sequence; {} MC-dropout samples for Bayesian PoseNet. Cells are median translation and rotation errors on the test split.",
        if quick {
            "**Quick mode** (smoke test; too little training for the paper's claims). "
        } else {
            ""
        },
        s.width,
        s.height,
        s.frame_rate_hz,
        plan.crop[0],
        plan.crop[1],
        plan.feature_grid[0],
        plan.feature_grid[1],
        plan.clip_length,
        plan.eval_windows,
        plan.mc_samples,
    )
}

fn render(preset: Preset, plan: &Plan, dir: &Path) -> anyhow::Result<()> {
    let pb = bar(
        (plan.synth.sequences * plan.synth.frames) as u64,
        &format!("rendering {}", preset.name()),
    );
    render_scene(preset, &plan.synth, dir, &|| pb.inc(1))
        .with_context(|| format!("rendering {} into {}", preset.name(), dir.display()))?;
    pb.finish_and_clear();
    Ok(())
}

/// Train one run into `run_dir`, replacing a previous demo's run there.
fn train_run(config: TrainConfig, run_dir: &Path, device: &burn::prelude::Device) -> anyhow::Result<()> {
    if run_dir.join("config.toml").is_file() {
        std::fs::remove_dir_all(run_dir)
            .with_context(|| format!("removing the previous run {}", run_dir.display()))?;
    }
    let options = TrainOptions {
        run_dir: run_dir.to_path_buf(),
        resume: false,
        progress: true,
        cache_dir: None,
    };
    train(config, &options, device).with_context(|| format!("training {}", run_dir.display()))?;
    Ok(())
}

fn score_forest(dataset: &Dataset, plan: &Plan) -> anyhow::Result<MethodResult> {
    let forest = train_on_dataset(dataset, &plan.forest).context("training the SCoRe Forest")?;
    let estimates = localize_split(&forest, dataset, Split::Test, &plan.localize, plan.forest.seed)
        .context("localizing with the SCoRe Forest")?;
    method_result(SCORE_FOREST, dataset, Split::Test, |seq| {
        let est = estimates
            .iter()
            .find(|s| s.sequence == seq.name)
            .with_context(|| format!("the forest did not localize sequence {}", seq.name))?;
        Ok::<_, anyhow::Error>(
            est.frames
                .iter()
                .map(|f| f.result.as_ref().ok().map(|p| p.pose))
                .collect(),
        )
    })
}

/// The paper's claims checked on the aliased scene, one sentence each, stating the numbers.
fn claims(scenes: &[SceneEvaluation], window: Option<&Vec<WindowRow>>) -> Vec<String> {
    let mut out = Vec::new();
    let Some(aliased) = scenes.iter().find(|s| s.info.name == Preset::Aliased.name()) else {
        return out;
    };
    let median = |name: &str| {
        aliased
            .methods
            .iter()
            .find(|m| m.method == name)
            .and_then(|m| MethodMetrics::of(m).median_translation_m)
    };
    if let (Some(v), Some(p)) = (median(VIDLOC), median(POSENET)) {
        let ratio = v / p;
        out.push(format!(
            "VidLoc's median translation error is {:.2}× PoseNet's ({v:.3} m vs {p:.3} m): claim (≤ 0.5×) {}.",
            ratio,
            if ratio <= 0.5 { "holds" } else { "does NOT hold" }
        ));
    }
    if let (Some(v), Some(s)) = (median(VIDLOC), median(SMOOTHING)) {
        out.push(format!(
            "VidLoc {v:.3} m vs smoothing baseline {s:.3} m: claim (VidLoc below) {}.",
            if v < s { "holds" } else { "does NOT hold" }
        ));
    }
    if let Some(rows) = window {
        let e: Vec<f64> = rows
            .iter()
            .filter_map(|r| r.metrics.median_translation_m)
            .collect();
        if let (Some(first), Some(last)) = (e.first(), e.last()) {
            let rises = e.windows(2).filter(|w| w[1] > w[0]).count();
            out.push(format!(
                "Window length: median error {first:.3} m at T={} → {last:.3} m at T={} ({rises} of {} steps rise): \
                 claim (falls as T grows) {}.",
                rows[0].length,
                rows[rows.len() - 1].length,
                e.len().saturating_sub(1),
                if last < first && rises * 3 <= e.len() { "holds" } else { "does NOT hold" }
            ));
        }
    }
    out
}

/// Test frames of the aliased scene whose view shows only a twin room (the same image exists in
/// the other twin), as (sequence, frame index).
fn twin_room_frames(
    preset: Preset,
    plan: &Plan,
    dataset: &Dataset,
) -> anyhow::Result<BTreeSet<(String, usize)>> {
    let spec = preset.build();
    let camera = Camera::seven_scenes(plan.synth.width, plan.synth.height).context("demo camera")?;
    let renderer = Renderer::new(&spec.scene, camera);
    Ok(dataset
        .frames(Split::Test)
        .filter(|f| twin_view(&renderer, &f.pose).is_some())
        .map(|f| (f.sequence.clone(), f.index))
        .collect())
}

/// Median translation error of each method on the twin-room (ambiguous) test frames and on the
/// others: where the methods differ, and why.
fn split_by_aliasing(scene: &SceneEvaluation, views: &BTreeSet<(String, usize)>) -> Vec<String> {
    let total = scene.methods.first().map(|m| m.frames().count()).unwrap_or(0);
    let mut out = vec![format!(
        "{} of {total} aliased-scene test frames show only a twin room (the same image exists in the other twin).",
        views.len()
    )];
    for m in &scene.methods {
        let part = |ambiguous: bool| {
            let e: Vec<f64> = m
                .sequences
                .iter()
                .flat_map(|s| s.frames.iter().map(move |f| (s, f)))
                .filter(|(s, f)| views.contains(&(s.sequence.clone(), f.index)) == ambiguous)
                .filter_map(|(_, f)| f.error().map(|e| e.translation_m))
                .collect();
            if e.is_empty() {
                "–".to_string()
            } else {
                format!("{:.3} m", vidloc_geometry::median(&e))
            }
        };
        out.push(format!(
            "{}: median {} on twin-room frames, {} on the others.",
            m.method,
            part(true),
            part(false)
        ));
    }
    out
}

/// The evaluation window of a VidLoc run: the candidate with the lowest median translation
/// error on the training sequence(s) the run did not train on; returns it and a note.
fn choose_window(
    run: &LoadedRun,
    dataset: &Dataset,
    candidates: &[usize],
) -> anyhow::Result<(usize, String)> {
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
    let best = scores
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|s| s.0)
        .context("no window candidates")?;
    let listed: Vec<String> = scores.iter().map(|(t, e)| format!("T={t}: {e:.3} m")).collect();
    Ok((
        best,
        format!(
            "T = {best} (median error on {} {}: {})",
            frames.labels.join(", "),
            if frames.held_out {
                "(held out from training)"
            } else {
                "(training split)"
            },
            listed.join(", ")
        ),
    ))
}
