//! `vidloc predict --model MODEL --temporal`: every frame localized with its distinct
//! hypotheses (and the previous frame's, tracked), pushed into the temporal model's lattice,
//! and a frame's pose emitted once `lag` more frames are in (at the end, offline), as `vidloc
//! forest eval --temporal` chooses them, the chosen pose refined on more of the frame's pixels
//! (the pending frames' images are kept until then).

use std::collections::VecDeque;
use std::sync::Arc;

use vidloc_forest::dataset::temporal::refine_seed;
use vidloc_forest::temporal::{Lattice, candidates};
use vidloc_forest::{
    Forest, LocalizeConfig, MotionPrior, RansacHypotheses, RgbdImage, TemporalConfig, TemporalSource,
};
use vidloc_geometry::Pose;
use vidloc_nn::inference::InputFrame;

use super::{SeedOf, frame_image};
use crate::run::{Localizer, Outcome};
use crate::{PredictError, UncertaintyRecord};

/// What a pending frame's record needs.
struct Pending {
    timestamp: f64,
    hypotheses: RansacHypotheses,
    /// The frame, kept for refining its chosen pose (with `refine_pixels` only).
    image: Option<RgbdImage>,
}

pub(super) struct TemporalLocalizer {
    forest: Arc<Forest>,
    localize: LocalizeConfig,
    config: TemporalConfig,
    seed: SeedOf,
    lattice: Lattice,
    /// Frames not emitted yet, from frame `next` on.
    pending: VecDeque<Pending>,
    next: usize,
    /// The previous frame's accepted poses (tracked into the next frame).
    priors: Vec<Pose>,
}

impl TemporalLocalizer {
    pub(super) fn new(
        forest: Arc<Forest>,
        localize: LocalizeConfig,
        config: TemporalConfig,
        prior: MotionPrior,
        seed: SeedOf,
    ) -> TemporalLocalizer {
        TemporalLocalizer {
            lattice: Lattice::new(prior, config.clone()),
            forest,
            localize,
            config,
            seed,
            pending: VecDeque::new(),
            next: 0,
            priors: Vec::new(),
        }
    }

    /// The outcome of the oldest pending frame, decided with `lag` frames after it.
    fn emit(&mut self, lag: usize) -> Option<Outcome> {
        let p = self.pending.pop_front()?;
        let frame = self.next;
        self.next += 1;
        let mut e = self.lattice.decide(frame, lag);
        // A streaming choice never reads the frames before the bridged gap again: a stream of
        // any length holds its lag, that gap and the motion prior's maximum gap.
        if self.config.lag.is_some() {
            self.lattice
                .forget_before(self.next.saturating_sub(self.config.bridge_frames));
        }
        if let (Some(image), Some(pose)) = (&p.image, e.pose) {
            let forest = &self.forest;
            let draws = refine_seed((self.seed)(frame));
            let pixels = self.config.refine_pixels;
            if let Some(refined) =
                forest.refine(image, &forest.info.camera, &self.localize, pixels, &pose, draws)
            {
                e.pose = Some(refined.pose);
            }
        }
        let accepted: Vec<_> = p.hypotheses.accepted().collect();
        let (source, hypothesis) = match e.source {
            TemporalSource::Chosen(h) => ("chosen", Some(h)),
            TemporalSource::Bridged => ("bridged", None),
            TemporalSource::None => ("none", None),
        };
        let uncertainty = if e.pose.is_some() {
            UncertaintyRecord::ForestTemporal {
                source: source.to_string(),
                hypotheses: accepted.len(),
                hypothesis,
                inliers: hypothesis.map(|h| accepted[h].inliers),
                observations: hypothesis.map(|h| accepted[h].observations),
            }
        } else {
            UncertaintyRecord::NoEstimate {
                reason: match &p.hypotheses.best {
                    Err(why) if accepted.is_empty() => why.to_string(),
                    _ => "no hypothesis consistent with the trajectory, and no short gap to bridge".into(),
                },
            }
        };
        Some(Outcome {
            frame,
            timestamp: p.timestamp,
            estimate: e.pose,
            uncertainty,
        })
    }
}

impl Localizer for TemporalLocalizer {
    fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError> {
        let index = self.lattice.len();
        let timestamp = frame.timestamp;
        let image = frame_image(&self.forest, frame, name, index)?;
        let priors = if self.config.track {
            std::mem::take(&mut self.priors)
        } else {
            Vec::new()
        };
        let hypotheses = self.forest.localize_hypotheses(
            &image,
            &self.forest.info.camera,
            &self.localize,
            &self.config.hypotheses,
            &priors,
            (self.seed)(index),
        );
        self.priors = hypotheses.accepted().map(|p| p.pose.0).collect();
        self.lattice.push(candidates(&hypotheses));
        self.pending.push_back(Pending {
            timestamp,
            hypotheses,
            image: (self.config.refine_pixels > 0).then_some(image),
        });
        Ok(match self.config.lag {
            Some(lag) if index >= self.next + lag => self.emit(lag),
            _ => None,
        })
    }

    fn finish(&mut self) -> Result<Vec<Outcome>, PredictError> {
        // The rest is decided on every frame there is (a lag past the end is the offline choice).
        let lag = self.config.lag.unwrap_or(usize::MAX);
        Ok(std::iter::from_fn(|| self.emit(lag)).collect())
    }
}
