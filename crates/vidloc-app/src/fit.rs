//! `vidloc fit`: the own-data recipe in one call — PoseNet and VidLoc heads on frozen ImageNet
//! features (EfficientNet-Lite0; VidLoc also on RGB-D where every training frame has depth),
//! trained with the shipped configs (`crates/vidloc-nn/configs/effnet-frozen-*.toml`, built in),
//! evaluated on the dataset's test split beside the mean training pose and the smoothing
//! baseline. The budget follows the data: the configs bound their runs in Adam steps
//! (`train.min_steps`), so a 100-frame capture and a 100 000-frame one are both trained enough.
//!
//! ```text
//! OUT/posenet/  OUT/vidloc/  [OUT/vidloc-rgbd/]   run directories, ready for predict and serve
//! OUT/eval/                                       vidloc eval's table, metrics.json, figures, pose logs
//! OUT/fit.md   OUT/fit.json                       the table with each run's training time
//! ```
//!
//! Running it again on the same OUT continues what is unfinished (a finished run is kept as it
//! is), so a killed `fit` is restarted with the same command.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use vidloc_data::Split;
use vidloc_eval::protocol::EvalOptions;
use vidloc_nn::Device;
use vidloc_nn::config::TrainConfig;
use vidloc_nn::train::{TrainOptions, checkpoint};

use crate::AppError;
use crate::eval::{EvalRequest, evaluate, open_dataset};
use crate::train::train_run;

/// A built-in recipe: run directory name and the shipped config it trains.
struct Recipe {
    name: &'static str,
    file: &'static str,
    text: &'static str,
    needs_depth: bool,
}

const RECIPES: [Recipe; 3] = [
    Recipe {
        name: "posenet",
        file: "effnet-frozen-posenet.toml",
        text: include_str!("../../vidloc-nn/configs/effnet-frozen-posenet.toml"),
        needs_depth: false,
    },
    Recipe {
        name: "vidloc",
        file: "effnet-frozen-vidloc.toml",
        text: include_str!("../../vidloc-nn/configs/effnet-frozen-vidloc.toml"),
        needs_depth: false,
    },
    Recipe {
        name: "vidloc-rgbd",
        file: "effnet-frozen-vidloc-rgbd.toml",
        text: include_str!("../../vidloc-nn/configs/effnet-frozen-vidloc-rgbd.toml"),
        needs_depth: true,
    },
];

/// What to fit.
#[derive(Debug, Clone)]
pub struct FitRequest {
    /// Dataset root (any layout); needs a test split.
    pub data: PathBuf,
    /// Output directory (see the module doc).
    pub out: PathBuf,
    /// Progress bars and the training logs on stderr.
    pub progress: bool,
    /// Decoded-frame and feature cache directory (default `<dataset>/.vidloc-cache`).
    pub cache_dir: Option<PathBuf>,
    /// Extra `--set key=value` overrides applied to every recipe.
    pub overrides: Vec<String>,
}

/// One trained run of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FittedRun {
    /// Run directory name (`posenet`, `vidloc`, `vidloc-rgbd`).
    pub name: String,
    /// The run directory.
    pub dir: PathBuf,
    /// Epochs of the run and its Adam steps.
    pub epochs: usize,
    pub steps: usize,
    /// Wall-clock seconds of this invocation's training (0 when the run was already finished).
    pub train_seconds: f64,
}

/// `fit.json`.
#[derive(Debug, Clone, Serialize)]
pub struct FitSummary {
    pub dataset: String,
    pub train_frames: usize,
    pub test_frames: usize,
    pub runs: Vec<FittedRun>,
    /// The evaluation table (markdown).
    pub table: String,
}

/// Trains and evaluates; returns the summary (also written to `OUT/fit.{md,json}`).
pub fn fit(request: &FitRequest, device: &Device) -> Result<FitSummary, AppError> {
    let dataset = open_dataset(&request.data)?;
    let (train_frames, test_frames) = (
        dataset.frame_count(Split::Train),
        dataset.frame_count(Split::Test),
    );
    if test_frames == 0 {
        return Err(AppError::Invalid(format!(
            "{}: the dataset has no test split to evaluate on; for a single video add split.txt with \
             `chunk 60` and `test_every 3` (or `test NAME` for a whole recording), see `vidloc dataset info`",
            dataset.root.display()
        )));
    }
    let has_depth = dataset.frames(Split::Train).all(|f| f.depth.is_some());
    std::fs::create_dir_all(&request.out).map_err(|e| AppError::io(&request.out, e))?;
    let mut runs = Vec::new();
    for recipe in RECIPES.iter().filter(|r| !r.needs_depth || has_depth) {
        runs.push(fit_one(recipe, request, device)?);
    }
    let eval_out = request.out.join("eval");
    let table = evaluate(
        &EvalRequest {
            runs: runs.iter().map(|r| r.dir.clone()).collect(),
            data: request.data.clone(),
            out: eval_out,
            poses: Vec::new(),
            options: EvalOptions {
                mc_samples: 0,
                window: None,
                seed: 0,
            },
            window_candidates: Vec::new(),
            mean_pose: true,
        },
        device,
    )?;
    let summary = FitSummary {
        dataset: dataset.name.clone(),
        train_frames,
        test_frames,
        runs,
        table,
    };
    write_summary(&request.out, &summary)?;
    Ok(summary)
}

/// Trains (or continues, or keeps) one recipe's run.
fn fit_one(recipe: &Recipe, request: &FitRequest, device: &Device) -> Result<FittedRun, AppError> {
    let dir = request.out.join(recipe.name);
    let source = Path::new("<built-in>").join(recipe.file);
    let mut overrides = vec![format!(
        "data.path={}",
        toml::Value::String(request.data.to_string_lossy().into_owned())
    )];
    overrides.extend(request.overrides.iter().cloned());
    let mut config =
        TrainConfig::parse(recipe.text, &source, &overrides).map_err(|e| config_error(&dir, e))?;
    config
        .locate_weights(&source, None)
        .map_err(|e| config_error(&dir, e))?;
    let resume = checkpoint::existing(&dir, checkpoint::LAST).is_some();
    let options = TrainOptions {
        run_dir: dir.clone(),
        resume,
        progress: request.progress,
        cache_dir: request.cache_dir.clone(),
        stop: None,
    };
    let started = Instant::now();
    let outcome = train_run(config, &options, device)?;
    let last = outcome.epochs.last();
    Ok(FittedRun {
        name: recipe.name.to_string(),
        dir,
        epochs: last.map_or(0, |m| m.epoch),
        steps: last.map_or(0, |m| m.steps),
        train_seconds: started.elapsed().as_secs_f64(),
    })
}

fn config_error(dir: &Path, source: vidloc_nn::config::ConfigError) -> AppError {
    AppError::Train {
        run: dir.to_path_buf(),
        source: source.into(),
    }
}

/// `OUT/fit.md` (table and training times) and `OUT/fit.json`.
fn write_summary(out: &Path, summary: &FitSummary) -> Result<(), AppError> {
    let mut md = format!(
        "# vidloc fit: {}\n\n{} training frames, {} test frames.\n\n{}\n\n| run | epochs | Adam steps | training (s) |\n|---|---:|---:|---:|\n",
        summary.dataset,
        summary.train_frames,
        summary.test_frames,
        summary.table.trim_end()
    );
    for r in &summary.runs {
        md.push_str(&format!(
            "| {} | {} | {} | {:.1} |\n",
            r.name, r.epochs, r.steps, r.train_seconds
        ));
    }
    let md_path = out.join("fit.md");
    vidloc_data::atomic::write_bytes(&md_path, md.as_bytes()).map_err(|e| AppError::io(&md_path, e))?;
    let json_path = out.join("fit.json");
    let json = serde_json::to_string_pretty(summary)
        .map_err(|e| AppError::Invalid(format!("{}: {e}", json_path.display())))?;
    vidloc_data::atomic::write_bytes(&json_path, json.as_bytes()).map_err(|e| AppError::io(&json_path, e))
}
