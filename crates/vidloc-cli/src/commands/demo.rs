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

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use vidloc_data::{Dataset, Split};
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::window::window_markdown;
use vidloc_eval::{MethodMetrics, MethodResult, Report, WindowRow, method_result, slug};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_forest::{ForestConfig, LocalizeConfig, TreeConfig};
use vidloc_nn::config::{ModelKind, TrainConfig};
use vidloc_nn::train::{TrainOptions, train};
use vidloc_synth::{Preset, SynthOptions, render_scene};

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
    #[command(flatten)]
    device: DeviceArgs,
}

/// Sizes of one demo run.
#[derive(Debug, Clone)]
struct Plan {
    synth: SynthOptions,
    resize: u32,
    crop: [u32; 2],
    clip_length: usize,
    clip_stride: usize,
    epochs: [(ModelKind, usize); 3],
    batch_size: usize,
    learning_rate: f64,
    mc_samples: usize,
    forest: ForestConfig,
    localize: LocalizeConfig,
    window_lengths: Vec<usize>,
}

impl Plan {
    fn new(quick: bool, seed: u64) -> Plan {
        let synth = SynthOptions {
            seed,
            sequences: if quick { 3 } else { 4 },
            frames: if quick { 60 } else { 240 },
            width: if quick { 64 } else { 96 },
            height: if quick { 48 } else { 72 },
            sensor_noise: true,
            force: true,
        };
        let forest = ForestConfig {
            trees: if quick { 2 } else { 3 },
            frames_per_tree: if quick { 40 } else { 150 },
            pixels_per_frame: if quick { 300 } else { 800 },
            tree: TreeConfig {
                max_depth: if quick { 10 } else { 14 },
                ..TreeConfig::default()
            },
            seed,
        };
        let localize = LocalizeConfig {
            pixels: if quick { 300 } else { 1000 },
            ..LocalizeConfig::default()
        };
        Plan {
            synth,
            resize: if quick { 48 } else { 64 },
            crop: if quick { [48, 48] } else { [64, 64] },
            clip_length: if quick { 10 } else { 40 },
            clip_stride: if quick { 5 } else { 10 },
            epochs: if quick {
                [
                    (ModelKind::PoseNet, 2),
                    (ModelKind::VidLoc, 2),
                    (ModelKind::VidLocMdn, 2),
                ]
            } else {
                [
                    (ModelKind::PoseNet, 12),
                    (ModelKind::VidLoc, 12),
                    (ModelKind::VidLocMdn, 12),
                ]
            },
            batch_size: 8,
            learning_rate: 1e-3,
            mc_samples: if quick { 4 } else { 10 },
            forest,
            localize,
            window_lengths: vec![1, 2, 5, 10, 20, 50, 100, 200],
        }
    }

    fn train_config(&self, kind: ModelKind, epochs: usize, data: &Path, seed: u64) -> TrainConfig {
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
        c.train.epochs = epochs;
        c.train.batch_size = if kind == ModelKind::PoseNet {
            self.batch_size * 4
        } else {
            self.batch_size
        };
        c.train.learning_rate = self.learning_rate;
        c
    }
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
    };
    for preset in [Preset::Room, Preset::Aliased] {
        let name = preset.name();
        let data_dir = out.join("data").join(name);
        timings.time(format!("render {name}"), || render(preset, &plan, &data_dir))?;
        let dataset = Dataset::open(&data_dir)
            .with_context(|| format!("opening the rendered scene {}", data_dir.display()))?;
        let mut runs = Vec::new();
        for (kind, epochs) in plan.epochs {
            let run_dir = out.join("runs").join(name).join(kind_dir(kind));
            let config = plan.train_config(kind, epochs, &data_dir, args.seed);
            timings.time(format!("train {} on {name}", kind_dir(kind)), || {
                train_run(config, &run_dir, &device)
            })?;
            runs.push(LoadedRun::load(&run_dir, &device)?);
        }
        let forest = timings.time(format!("SCoRe Forest on {name}"), || {
            score_forest(&dataset, &plan)
        })?;
        let scene = timings.time(format!("evaluate {name}"), || {
            evaluate_scene(&dataset, &runs, vec![forest], &options)
        })?;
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
    let (calibrations, table) = timings.time("write outputs".into(), || {
        write_all(out, &scenes, &mut report, &style)
    })?;
    let claims = claims(&scenes, window.as_ref().map(|w| &w.0));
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
         (five rooms in a row, two of them identical copies 7 m apart, so single frames there are \
         ambiguous). Each has {} sequences of {} frames at {}×{} (the last third of the sequences \
         is the test split). Networks: small CNN backbone on {}×{} crops; VidLoc trained on clips \
         of {} frames and evaluated with windows of that length; {} MC-dropout samples for \
         Bayesian PoseNet. Cells are median translation and rotation errors on the test split.",
        if quick {
            "**Quick mode** (smoke test; too little training for the paper's claims). "
        } else {
            ""
        },
        s.sequences,
        s.frames,
        s.width,
        s.height,
        plan.crop[0],
        plan.crop[1],
        plan.clip_length,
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
    Ok(method_result(SCORE_FOREST, dataset, Split::Test, |seq| {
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
    })?)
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
