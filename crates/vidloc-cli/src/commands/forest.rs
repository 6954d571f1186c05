//! `vidloc forest`: the SCoRe Forest baseline (Shotton et al., CVPR 2013) on any RGB-D dataset
//! the data crate reads (7-Scenes, synthetic scenes, TUM RGB-D): `train` writes a model file,
//! `eval` relocalizes every test frame and writes the shared evaluation outputs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand, ValueEnum};
use vidloc_app::forest::{evaluate_forest, train_forest};
use vidloc_data::Split;
use vidloc_forest::{
    FeatureSet, ForestConfig, HypothesesConfig, LocalizeConfig, MeanShiftConfig, RansacConfig,
    TemporalConfig, TreeConfig,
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
    /// Training frames (drawn at random from all of them) whose pixels refill each tree's
    /// leaves; 0 refills from the tree's own frames.
    #[arg(long, default_value_t = ForestConfig::default().refill_frames)]
    refill_frames: usize,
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
    /// Output directory (created): poses/, errors.csv, forest_frames.csv, metrics.json, plots/
    /// (and forest_hypotheses.csv with --temporal).
    #[arg(long)]
    out: PathBuf,
    /// Split to relocalize.
    #[arg(long, default_value_t = Split::Test)]
    split: Split,
    #[command(flatten)]
    localize: LocalizeArgs,
    #[command(flatten)]
    temporal: TemporalArgs,
    /// With --temporal, stream: decide each frame once this many later frames are in (0: the
    /// forward filter only); without it, offline (Viterbi over the whole sequence).
    #[arg(long, requires = "temporal")]
    lag: Option<usize>,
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
        // One rule for every caller (forest eval, predict --forest, the library).
        config.validate()?;
        Ok(config)
    }
}

/// The temporal model over each frame's hypotheses (`vidloc forest eval`, `vidloc predict
/// --forest`).
#[derive(Args)]
pub(super) struct TemporalArgs {
    /// Keep each frame's best distinct RANSAC hypotheses and choose one per frame of a sequence
    /// with a motion prior learned from the training walks (the method `SCoRe Forest + temporal`).
    #[arg(long)]
    pub(super) temporal: bool,
    /// Distinct hypotheses kept per frame.
    #[arg(long, default_value_t = TemporalConfig::default().hypotheses.count)]
    temporal_hypotheses: usize,
    /// Hypotheses closer than this (metres) and …
    #[arg(long, default_value_t = TemporalConfig::default().hypotheses.min_translation_m)]
    distinct_m: f64,
    /// … than this (degrees) are one.
    #[arg(long, default_value_t = TemporalConfig::default().hypotheses.min_rotation_deg)]
    distinct_deg: f64,
    /// Do not refine the previous frame's hypotheses on each frame (frames then run in
    /// parallel, and a frame's hypotheses are RANSAC's own).
    #[arg(long)]
    no_tracking: bool,
    /// Refine each frame's chosen pose on up to this many of its pixels with depth (0: not).
    #[arg(long, default_value_t = TemporalConfig::default().refine_pixels)]
    refine_pixels: usize,
    /// Reward of a chosen hypothesis per unit of inlier share.
    #[arg(long, default_value_t = TemporalConfig::default().observation_weight)]
    observation_weight: f64,
    /// Cost of a frame without a choice.
    #[arg(long, default_value_t = TemporalConfig::default().skip_cost)]
    skip_cost: f64,
    /// Choices at most this many frames apart are linked by the motion prior.
    #[arg(long, default_value_t = TemporalConfig::default().max_gap)]
    max_gap: usize,
    /// Gaps of at most this many frames are bridged by interpolation.
    #[arg(long, default_value_t = TemporalConfig::default().bridge_frames)]
    bridge_frames: usize,
}

impl TemporalArgs {
    /// The temporal settings with `lag` (`None`: offline), checked, when `--temporal`.
    pub(super) fn config(&self, lag: Option<usize>) -> anyhow::Result<Option<TemporalConfig>> {
        if !self.temporal {
            return Ok(None);
        }
        let config = TemporalConfig {
            hypotheses: HypothesesConfig {
                count: self.temporal_hypotheses,
                min_translation_m: self.distinct_m,
                min_rotation_deg: self.distinct_deg,
            },
            track: !self.no_tracking,
            refine_pixels: self.refine_pixels,
            observation_weight: self.observation_weight,
            skip_cost: self.skip_cost,
            max_gap: self.max_gap,
            bridge_frames: self.bridge_frames,
            lag,
        };
        config.validate()?;
        Ok(Some(config))
    }
}

/// Run `vidloc forest …`.
pub fn run(args: ForestArgs) -> anyhow::Result<ExitCode> {
    match args.command {
        ForestCommand::Train(a) => train(a),
        ForestCommand::Eval(a) => eval(a),
    }
}

fn train(a: TrainArgs) -> anyhow::Result<ExitCode> {
    let config = ForestConfig {
        trees: a.trees,
        frames_per_tree: a.frames_per_tree,
        pixels_per_frame: a.pixels_per_frame,
        refill_pixels_per_frame: a.refill_pixels_per_frame,
        refill_frames: a.refill_frames,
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
    out!("{}", train_forest(&a.data, &config, &a.out)?.render());
    Ok(ExitCode::SUCCESS)
}

fn eval(a: EvalArgs) -> anyhow::Result<ExitCode> {
    let config = a.localize.config()?;
    let temporal = a.temporal.config(a.lag)?;
    let evaluation = evaluate_forest(
        &a.model,
        &a.data,
        a.split,
        &config,
        temporal.as_ref(),
        a.seed,
        &a.out,
    )?;
    out!("{}", evaluation.render());
    Ok(ExitCode::SUCCESS)
}
