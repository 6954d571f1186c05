//! How the forest localizes a frame and the temporal model over its hypotheses: the arguments
//! `vidloc forest eval` and `vidloc predict --model` share.

use clap::Args;
use vidloc_app::forest::{HypothesesConfig, LocalizeConfig, RansacConfig, TemporalConfig};

/// How a frame is localized (`vidloc forest eval`, `vidloc predict --model`).
#[derive(Args)]
pub(crate) struct LocalizeArgs {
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
    pub(crate) fn config(&self) -> anyhow::Result<LocalizeConfig> {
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
        // One rule for every caller (forest eval, predict --model, the library).
        config.validate()?;
        Ok(config)
    }
}

/// The temporal model over each frame's hypotheses (`vidloc forest eval`, `vidloc predict
/// --model`).
#[derive(Args)]
pub(crate) struct TemporalArgs {
    /// Keep each frame's best distinct RANSAC hypotheses and choose one per frame of a sequence
    /// with a motion prior learned from the training walks (the method `SCoRe Forest + temporal`).
    #[arg(long)]
    pub(crate) temporal: bool,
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
    pub(crate) fn config(&self, lag: Option<usize>) -> anyhow::Result<Option<TemporalConfig>> {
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
