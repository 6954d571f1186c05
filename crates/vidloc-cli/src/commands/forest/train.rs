//! `vidloc forest train`: grow the forest on a dataset's training split, write the model file.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use vidloc_app::forest::{FeatureSet, ForestConfig, MeanShiftConfig, TreeConfig, train_forest};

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
pub(super) struct TrainArgs {
    /// Dataset root with depth images: a 7-Scenes or synthetic scene directory, or a TUM RGB-D
    /// sequence directory (or a directory of TUM sequences).
    #[arg(long, value_name = "DIR")]
    data: PathBuf,
    /// Model file to write (written atomically).
    #[arg(long, value_name = "FILE", alias = "out")]
    output: PathBuf,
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

pub(super) fn run(a: TrainArgs) -> anyhow::Result<ExitCode> {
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
    out!("{}", train_forest(&a.data, &config, &a.output)?.render());
    Ok(ExitCode::SUCCESS)
}
