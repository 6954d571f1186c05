//! `vidloc predict --forest MODEL`: a SCoRe Forest on RGB-D frames of any source, through the
//! same loop, outputs and score as a trained network.
//!
//! * Every frame needs colour and depth (folders by the naming rule, list files with a depth
//!   column, RGB-D dataset sequences); the colour image is resized onto the depth grid as in
//!   `vidloc forest eval`. Depth is backprojected with the camera stored in the model (the depth
//!   camera the forest was trained on), so frames must come from that camera.
//! * A frame's record carries the RANSAC inlier count (`{"kind":"forest","inliers",
//!   "observations"}`), or `{"kind":"no_estimate","reason"}` with a `null` pose when RANSAC
//!   finds no pose it trusts; such a frame has **no line in `poses.txt`** (a TUM log holds poses
//!   only) and counts as a failure in `--score`.
//! * A frame draws its pixels and hypotheses with [`vidloc_forest::dataset::frame_seed`]`(seed,
//!   0, number)`, `number` being its frame number in a dataset sequence and its position in any
//!   other source: `vidloc forest eval`'s draws for the frames of the first sequence of its
//!   split, so for that sequence (or a split of one) the two give the same poses and `--score`
//!   the same numbers.

use std::path::Path;

use vidloc_data::frames::FrameSource;
use vidloc_eval::protocol::names::SCORE_FOREST;
use vidloc_forest::dataset::{frame_seed, rgbd_image};
use vidloc_forest::{Forest, LocalizeConfig};
use vidloc_nn::predict::InputFrame;

use crate::run::{Localizer, Outcome, check_score, run_source};
use crate::{FrameRecord, PredictError, PredictSummary, UncertaintyRecord};

/// How `predict --forest` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestPredictOptions {
    /// Pixels and RANSAC per frame (as `vidloc forest eval`).
    pub localize: LocalizeConfig,
    /// Seed of the per-frame draws.
    pub seed: u64,
    /// Compare against the source's ground truth (dataset sequences only).
    pub score: bool,
}

/// Localizes every frame of `source` with `forest`, writing the outputs of [`crate::predict`]
/// into `out` (method name `SCoRe Forest`).
pub fn predict_forest(
    forest: &Forest,
    source: FrameSource,
    out: &Path,
    options: &ForestPredictOptions,
    on_record: &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
) -> Result<PredictSummary, PredictError> {
    check_score(&source, options.score)?;
    let numbers = source
        .sequence
        .as_ref()
        .map(|seq| seq.frames.iter().map(|f| f.index).collect());
    let mut localizer = ForestLocalizer {
        forest,
        options,
        numbers,
        frames: 0,
    };
    run_source(
        &mut localizer,
        SCORE_FOREST.to_string(),
        source,
        out,
        options.score,
        on_record,
    )
}

struct ForestLocalizer<'a> {
    forest: &'a Forest,
    options: &'a ForestPredictOptions,
    /// A dataset sequence's frame numbers, in source order.
    numbers: Option<Vec<usize>>,
    frames: usize,
}

impl Localizer for ForestLocalizer<'_> {
    fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError> {
        let index = self.frames;
        self.frames += 1;
        let (Some(rgb), Some(depth)) = (frame.rgb, frame.depth) else {
            return Err(PredictError::Usage(format!(
                "{name} (frame {index}): no colour or no depth image; the forest needs both (RGB-D)"
            )));
        };
        let image = rgbd_image(depth, rgb)?;
        self.forest
            .check_frame_size(image.width(), image.height())
            .map_err(|e| PredictError::Usage(format!("{name} (frame {index}): {e}")))?;
        let number = self.numbers.as_ref().and_then(|n| n.get(index).copied());
        let seed = frame_seed(self.options.seed, 0, number.unwrap_or(index));
        let result = self
            .forest
            .localize(&image, &self.forest.info.camera, &self.options.localize, seed);
        let (estimate, uncertainty) = match result {
            Ok(p) => (
                Some(p.pose),
                UncertaintyRecord::Forest {
                    inliers: p.inliers,
                    observations: p.observations,
                },
            ),
            Err(why) => (
                None,
                UncertaintyRecord::NoEstimate {
                    reason: why.to_string(),
                },
            ),
        };
        Ok(Some(Outcome {
            frame: index,
            timestamp: frame.timestamp,
            estimate,
            uncertainty,
        }))
    }

    fn finish(&mut self) -> Result<Vec<Outcome>, PredictError> {
        Ok(Vec::new())
    }
}
