//! `vidloc forest`: the SCoRe Forest baseline (Shotton et al., CVPR 2013) on any RGB-D dataset
//! the data crate reads (7-Scenes, synthetic scenes, TUM RGB-D): `train` writes a model file,
//! `eval` relocalizes every test frame and writes the shared evaluation outputs.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand, ValueEnum};
use vidloc_app::forest::evaluate_forest;
use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::train_on_dataset;
use vidloc_forest::{
    FeatureSet, ForestConfig, LocalizeConfig, MeanShiftConfig, RansacConfig, TreeConfig, model_io,
};
/// Train and evaluate the SCoRe Forest baseline (scene-coordinate regression forest + preemptive
/// RANSAC, from RGB-D frames).
#[derive(Args)]
pub struct ForestArgs {
    #[command(subcommand)]
    command: ForestCommand,
}

#[derive(Subcommand)]
enum ForestCommand {
    /// Train a forest on the training split of a dataset and write the model file.
    Train(TrainArgs),
    /// Relocalize every frame of a split with a trained forest; write pose logs, per-frame errors,
    /// metrics.json and plots.
    Eval(EvalArgs),
}

/// Which split features training draws from.
#[derive(Clone, Copy, ValueEnum)]
enum Features {
    /// Depth differences only.
    Depth,
    /// Colour differences only (DA-RGB).
    Rgb,
    /// Both, half and half (Shotton et al.'s best).
    Both,
}

#[derive(Args)]
struct TrainArgs {
    /// Dataset root with depth images: a 7-Scenes or synthetic scene directory, or a TUM RGB-D
    /// sequence directory (or a directory of TUM sequences).
    #[arg(long)]
    data: PathBuf,
    /// Model file to write (written atomically).
    #[arg(long)]
    out: PathBuf,
    /// Number of trees.
    #[arg(long, default_value_t = ForestConfig::default().trees)]
    trees: usize,
    /// Maximum tree depth.
    #[arg(long, default_value_t = TreeConfig::default().max_depth)]
    depth: usize,
    /// Training frames drawn for each tree (all frames when there are fewer).
    #[arg(long, default_value_t = ForestConfig::default().frames_per_tree)]
    frames_per_tree: usize,
    /// Pixels with depth drawn from each of those frames to grow the splits.
    #[arg(long, default_value_t = ForestConfig::default().pixels_per_frame)]
    pixels_per_frame: usize,
    /// Pixels with depth per frame pushed down each grown tree to find its leaf modes
    /// (Shotton et al.'s leaf refill); 0 keeps the modes of the growing pixels.
    #[arg(long, default_value_t = ForestConfig::default().refill_pixels_per_frame)]
    refill_pixels_per_frame: usize,
    /// Candidate split features tried at each node.
    #[arg(long, default_value_t = TreeConfig::default().features_per_node)]
    features_per_node: usize,
    /// At most this many of a node's pixels (drawn at random) rank the candidate splits.
    #[arg(long, default_value_t = TreeConfig::default().split_samples)]
    split_samples: usize,
    /// Fewest pixels on either side of a split.
    #[arg(long, default_value_t = TreeConfig::default().min_samples_leaf)]
    min_samples_leaf: usize,
    /// Feature probe offsets are drawn in ±this many metres in the scene (divided by the pixel's
    /// depth and multiplied by the focal length to give pixels).
    #[arg(long, default_value_t = TreeConfig::default().max_offset_m)]
    max_offset_m: f32,
    /// Feature kinds to draw.
    #[arg(long, value_enum, default_value_t = Features::Both)]
    features: Features,
    /// Scene-coordinate modes kept per leaf (mean shift).
    #[arg(long, default_value_t = MeanShiftConfig::default().max_modes)]
    modes_per_leaf: usize,
    /// Mean-shift kernel bandwidth, metres.
    #[arg(long, default_value_t = MeanShiftConfig::default().bandwidth_m)]
    bandwidth_m: f32,
    /// Seed of every random choice (same seed and data, same model).
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

#[derive(Args)]
struct EvalArgs {
    /// Model file written by `vidloc forest train`.
    #[arg(long)]
    model: PathBuf,
    /// Dataset root (as for `train`).
    #[arg(long)]
    data: PathBuf,
    /// Output directory (created): poses/, errors.csv, forest_frames.csv, metrics.json, plots/.
    #[arg(long)]
    out: PathBuf,
    /// Split to relocalize.
    #[arg(long, default_value_t = Split::Test)]
    split: Split,
    #[command(flatten)]
    localize: LocalizeArgs,
    /// Seed of the per-frame pixel and RANSAC draws.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// How a frame is localized (`vidloc forest eval`, `vidloc predict --forest`).
#[derive(Args)]
pub(super) struct LocalizeArgs {
    /// Pixels with depth drawn per frame and pushed through the forest.
    #[arg(long, default_value_t = LocalizeConfig::default().pixels)]
    pixels: usize,
    /// Initial RANSAC hypotheses per frame.
    #[arg(long, default_value_t = RansacConfig::default().hypotheses)]
    hypotheses: usize,
    /// Pixels scored per preemptive RANSAC round.
    #[arg(long, default_value_t = RansacConfig::default().batch_size)]
    batch_size: usize,
    /// Inlier distance between a predicted and a transformed camera point, metres.
    #[arg(long, default_value_t = RansacConfig::default().inlier_threshold_m)]
    inlier_threshold_m: f64,
    /// … or this many pixel footprints (depth / focal length) at the pixel's depth, if larger.
    #[arg(long, default_value_t = RansacConfig::default().inlier_threshold_px)]
    inlier_threshold_px: f64,
    /// A frame whose best pose has fewer inliers gets no estimate.
    #[arg(long, default_value_t = RansacConfig::default().min_inliers)]
    min_inliers: usize,
    /// A frame whose best pose explains less than this share of its pixels gets no estimate.
    #[arg(long, default_value_t = RansacConfig::default().min_inlier_fraction)]
    min_inlier_fraction: f64,
}

impl LocalizeArgs {
    /// The localization settings, checked.
    pub(super) fn config(&self) -> anyhow::Result<LocalizeConfig> {
        let a = self;
        let config = LocalizeConfig {
            pixels: a.pixels,
            ransac: RansacConfig {
                hypotheses: a.hypotheses,
                batch_size: a.batch_size,
                inlier_threshold_m: a.inlier_threshold_m,
                inlier_threshold_px: a.inlier_threshold_px,
                min_inliers: a.min_inliers,
                min_inlier_fraction: a.min_inlier_fraction,
                ..RansacConfig::default()
            },
        };
        if config.pixels == 0 || config.ransac.hypotheses == 0 || config.ransac.batch_size == 0 {
            anyhow::bail!("--pixels, --hypotheses and --batch-size must be at least 1");
        }
        if !(0.0..=1.0).contains(&config.ransac.min_inlier_fraction) {
            anyhow::bail!("--min-inlier-fraction must be between 0 and 1");
        }
        if !(config.ransac.inlier_threshold_m.is_finite() && config.ransac.inlier_threshold_m > 0.0) {
            anyhow::bail!("--inlier-threshold-m must be a positive number of metres");
        }
        if !(config.ransac.inlier_threshold_px.is_finite() && config.ransac.inlier_threshold_px >= 0.0) {
            anyhow::bail!("--inlier-threshold-px must be a non-negative number of pixels");
        }
        Ok(config)
    }
}

/// Run `vidloc forest …`.
pub fn run(args: ForestArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ForestCommand::Train(a) => train(a),
        ForestCommand::Eval(a) => eval(a),
    }
}

fn open(dir: &Path) -> anyhow::Result<Dataset> {
    Dataset::open(dir).with_context(|| format!("cannot open dataset {}", dir.display()))
}

fn train(a: TrainArgs) -> anyhow::Result<ExitCode> {
    let dataset = open(&a.data)?;
    let config = ForestConfig {
        trees: a.trees,
        frames_per_tree: a.frames_per_tree,
        pixels_per_frame: a.pixels_per_frame,
        refill_pixels_per_frame: a.refill_pixels_per_frame,
        tree: TreeConfig {
            max_depth: a.depth,
            features_per_node: a.features_per_node,
            split_samples: a.split_samples,
            min_samples_leaf: a.min_samples_leaf,
            max_offset_m: a.max_offset_m,
            feature_set: match a.features {
                Features::Depth => FeatureSet::Depth,
                Features::Rgb => FeatureSet::Rgb,
                Features::Both => FeatureSet::DepthAndRgb,
            },
            mean_shift: MeanShiftConfig {
                bandwidth_m: a.bandwidth_m,
                max_modes: a.modes_per_leaf,
                ..MeanShiftConfig::default()
            },
        },
        seed: a.seed,
    };
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let forest = train_on_dataset(&dataset, &config)?;
    model_io::save(&forest, &a.out)?;
    let nodes: usize = forest.trees.iter().map(|t| t.nodes().len()).sum();
    let leaves: usize = forest.trees.iter().map(|t| t.leaves().len()).sum();
    let depth = forest.trees.iter().map(|t| t.depth()).max().unwrap_or(0);
    let size = std::fs::metadata(&a.out).map(|m| m.len()).unwrap_or(0);
    outln!(
        "trained {} trees on {} ({} training frames): {nodes} nodes, {leaves} leaves, depth {depth}, {:.1} s",
        forest.trees.len(),
        dataset.name,
        dataset.frame_count(Split::Train),
        forest.info.train_seconds
    );
    outln!("wrote {} ({:.1} KiB)", a.out.display(), size as f64 / 1024.0);
    Ok(ExitCode::SUCCESS)
}

fn eval(a: EvalArgs) -> anyhow::Result<ExitCode> {
    let config = a.localize.config()?;
    let evaluation = evaluate_forest(&a.model, &a.data, a.split, &config, a.seed, &a.out)?;
    let metrics = &evaluation.metrics;
    let shared = &metrics.shared;

    // An all-frames median is `None` when infinite; an answered-frames one when nothing answered.
    let fmt_or = |v: Option<f64>, scale: f64, unit: &str, none: &str| {
        v.map_or(none.to_string(), |x| format!("{:.2} {unit}", x * scale))
    };
    let fmt = |v, scale, unit| fmt_or(v, scale, unit, "∞");
    let fmt_answered = |v, scale, unit| fmt_or(v, scale, unit, "n/a");
    outln!(
        "{} ({} split, {} frames): median over all frames {} / {}; {:.1} % within 5 cm/5°, {:.1} % within 2 cm/2° (all frames)",
        evaluation.dataset,
        a.split,
        shared.frames,
        fmt(shared.median_translation_m, 100.0, "cm"),
        fmt(shared.median_rotation_deg, 1.0, "°"),
        shared.pct_5cm_5deg,
        shared.pct_2cm_2deg,
    );
    outln!(
        "no estimate for {} of {} frames ({:.1} %); over the answered frames only: median {} / {}, mean {} / {}",
        shared.frames_without_estimate,
        shared.frames,
        100.0 * metrics.fraction_without_estimate,
        fmt_answered(shared.answered_median_translation_m, 100.0, "cm"),
        fmt_answered(shared.answered_median_rotation_deg, 1.0, "°"),
        fmt_answered(shared.answered_mean_translation_m, 100.0, "cm"),
        fmt_answered(shared.answered_mean_rotation_deg, 1.0, "°"),
    );
    outln!(
        "localization {:.1} ms/frame (median), training took {:.1} s",
        metrics.test_ms_per_frame_median,
        metrics.train_seconds
    );
    outln!("wrote {}", a.out.display());
    Ok(ExitCode::SUCCESS)
}
