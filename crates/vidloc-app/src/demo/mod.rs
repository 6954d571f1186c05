//! `vidloc demo`: the whole paper in one call, with no data to download. It renders the built-in
//! synthetic scenes (a distinctive `room` and the perceptually `aliased` chain of rooms with
//! identical twins; on request the outdoor `street` route in the RobotCar layout, read back
//! through the RobotCar reader), trains PoseNet, VidLoc and VidLoc with the mixture-density head as the plan
//! ([`plan`]) says, trains and runs the SCoRe Forest, evaluates every method of the paper's
//! Table 1 through `vidloc-eval`'s protocol, runs the window-length study and the uncertainty
//! calibration where the plan asks for them, the paper's outdoor trajectory figures (VidLoc at
//! several window lengths over the ground truth, error CDF and histogram) where the plan asks for
//! them (`eval.trajectories`, the street), checks the paper's claims and writes `report.md` with
//! every figure next to it. Scenes without depth (the street) have no SCoRe Forest.
//!
//! Layout under `out`: `data/<scene>/` (rendered datasets), `runs/<scene>/<model>/` (training
//! runs), `<scene>/` (per-scene outputs, see `vidloc eval`; `<scene>/trajectories/`, see
//! `vidloc experiment trajectories`), `metrics.json`, `table.md`,
//! `report.md`. A second demo in the same directory replaces what the first wrote there.

mod background;
pub mod plan;
mod scene;
mod summary;

use std::path::{Path, PathBuf};
use std::time::Instant;

use vidloc_eval::Report;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{WINDOW_PNG, WindowStudy, claims, split_by_aliasing, write_all};
use vidloc_eval::trajectories::TrajectoryStudy;
use vidloc_eval::window::window_markdown;
use vidloc_nn::Device;
use vidloc_synth::{Preset, SceneChoice};

pub use plan::{Plan, PlanFile};
pub use scene::aliased_twin_frames;
pub use summary::DemoSummary;

use crate::AppError;
use scene::{SceneExtras, run_scene};

/// What to run.
#[derive(Debug, Clone)]
pub struct DemoRequest {
    /// Output directory.
    pub out: PathBuf,
    /// The plan.
    pub plan: PlanFile,
    /// Whether the plan is the built-in quick one (the report says its numbers are no claims).
    pub quick: bool,
    /// Seed of rendering, training and evaluation.
    pub seed: u64,
    /// The scenes, run in [`SceneChoice::ALL`]'s order.
    pub scenes: Vec<SceneChoice>,
}

/// Wall-clock seconds of each step, for the report.
#[derive(Default)]
pub(crate) struct Timings(pub(crate) Vec<(String, f64)>);

impl Timings {
    pub(crate) fn time<T>(
        &mut self,
        what: String,
        f: impl FnOnce() -> Result<T, AppError>,
    ) -> Result<T, AppError> {
        let t = Instant::now();
        let r = f()?;
        self.record(what, t.elapsed().as_secs_f64());
        Ok(r)
    }

    /// A step timed elsewhere (e.g. on another thread).
    pub(crate) fn record(&mut self, what: String, seconds: f64) {
        self.0.push((what, seconds));
    }
}

/// Run the demo; returns what to print.
pub fn run_demo(request: &DemoRequest, device: &Device) -> Result<DemoSummary, AppError> {
    let start = Instant::now();
    let out = &request.out;
    std::fs::create_dir_all(out).map_err(|e| AppError::io(out, e))?;
    let common = request.plan.common()?;
    let mut timings = Timings::default();
    let mut evaluations = Vec::new();
    let mut extras: Vec<SceneExtras> = Vec::new();
    for scene in SceneChoice::ALL
        .into_iter()
        .filter(|s| request.scenes.contains(s))
    {
        let plan = request.plan.for_scene(scene)?;
        let (evaluation, extra) = run_scene(scene, &plan, request.seed, out, device, &mut timings)?;
        evaluations.push(evaluation);
        extras.push(extra);
    }
    let style = PlotStyle::detect();
    let mut report = Report::new("vidloc demo: VidLoc and its baselines on synthetic scenes");
    report.paragraph(&intro(&common, request.quick));
    report.bullets(&extras.iter().map(|r| r.size_note.as_str()).collect::<Vec<_>>());
    report.paragraph("VidLoc's evaluation window, chosen on the held-out training sequence:");
    report.bullets(
        &extras
            .iter()
            .filter_map(|r| r.window_note.as_deref())
            .collect::<Vec<_>>(),
    );
    let (calibrations, table) = timings.time("write outputs".into(), || {
        Ok(write_all(out, &evaluations, &mut report, &style)?)
    })?;
    let mut claim_lines = Vec::new();
    for (evaluation, extra) in evaluations.iter().zip(&extras) {
        if extra.scene == SceneChoice::Indoor(Preset::Aliased) {
            claim_lines = claims(evaluation, extra.study.as_ref().map(|s| s.rows.as_slice()));
            if let Some(views) = &evaluation.ambiguous_frames {
                claim_lines.extend(split_by_aliasing(evaluation, views));
            }
        }
    }
    report.heading("The paper's claims on the aliased scene");
    report.bullets(&claim_lines);
    let mut trajectories: Vec<(String, TrajectoryStudy)> = Vec::new();
    for extra in &mut extras {
        if let Some((study, lines)) = extra.trajectories.take() {
            report_trajectories(&mut report, out, extra.scene.name(), &study, &lines);
            claim_lines.extend(lines);
            trajectories.push((extra.scene.name().to_string(), study));
        }
    }
    let studies: Vec<(String, WindowStudy)> = extras
        .into_iter()
        .filter_map(|r| r.study.map(|s| (r.scene.name().to_string(), s)))
        .collect();
    for (scene, study) in &studies {
        report.heading(&format!("Window length ({scene} scene, VidLoc)"));
        report.paragraph(&window_markdown(&study.rows));
        report.bullets(&study.notes);
        report.image(
            &Path::new(scene).join(WINDOW_PNG),
            "median translation error against window length T",
        );
    }
    report.heading("Timings (this machine)");
    let mut lines: Vec<String> = timings.0.iter().map(|(w, s)| format!("{w}: {s:.1} s")).collect();
    lines.push(format!("total: {:.1} s", start.elapsed().as_secs_f64()));
    report.bullets(&lines);
    let report_path = out.join("report.md");
    report.write(&report_path)?;
    Ok(DemoSummary {
        table,
        studies,
        trajectories,
        calibrations,
        claims: claim_lines,
        report: report_path,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The outdoor figures of one scene: the table per window length, the claims, the trajectories
/// per test sequence and the error distribution.
fn report_trajectories(
    report: &mut Report,
    out: &Path,
    scene: &str,
    study: &TrajectoryStudy,
    claims: &[String],
) {
    report.heading(&format!(
        "Outdoor trajectories ({scene} scene, VidLoc at window lengths {:?})",
        study.rows.iter().map(|r| r.length).collect::<Vec<_>>()
    ));
    report.paragraph(&window_markdown(&study.rows));
    report.bullets(claims);
    report.bullets(&study.notes);
    for file in study
        .files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
    {
        let relative = file.strip_prefix(out).unwrap_or(file);
        let stem = file.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        let caption = if let Some(seq) = stem.strip_prefix("trajectory_") {
            format!("{seq}: estimated trajectories over the ground truth (top view)")
        } else if stem.starts_with("error_cdf") {
            format!("translation error CDF at T={}", study.cdf_length)
        } else {
            format!("translation error histogram at T={}", study.cdf_length)
        };
        report.image(relative, &caption);
    }
}

fn intro(plan: &Plan, quick: bool) -> String {
    let s = &plan.synth;
    format!(
        "{}Two rendered scenes in the 7-Scenes layout: `room` (one distinctive room) and `aliased` \
         (five rooms in a row, two of them identical copies 8.5 m apart, so single frames there are \
         ambiguous). Frames are {}×{}; the last third of each scene's sequences is the \
         test split, and the last training sequences (per scene below) are held out from training for \
         validation and for choosing the smoothing λ and VidLoc's window. Frames are {} Hz. Networks: small CNN backbone on the whole {}×{} frame, its last \
         feature map pooled to {}×{} cells; VidLoc heads trained on the frozen PoseNet backbone's \
         features over clips (per scene below), evaluated with the window (of {:?} frames) that is best on the held-out \
         training sequence; {} MC-dropout samples for Bayesian PoseNet. Cells are median translation and rotation errors on the test split.",
        if quick {
            "**Quick mode** (smoke test; too little training for the paper's claims). "
        } else {
            ""
        },
        s.width,
        s.height,
        s.frame_rate_hz,
        plan.frames.crop[0],
        plan.frames.crop[1],
        plan.network.feature_grid[0],
        plan.network.feature_grid[1],
        plan.eval.windows,
        plan.eval.mc_samples,
    )
}
