//! `vidloc predict --model MODEL`: a SCoRe Forest on RGB-D frames of any source, through the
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
//! * With [`ForestPredictOptions::temporal`], the temporal model of `vidloc forest eval
//!   --temporal` ([`temporal`]), streaming with a fixed lag or offline.

mod temporal;

use std::path::Path;
use std::sync::Arc;

use vidloc_eval::protocol::names::{SCORE_FOREST, SCORE_FOREST_TEMPORAL};
use vidloc_forest::RgbdImage;
use vidloc_forest::dataset::{frame_seed, rgbd_image};
use vidloc_forest::{Forest, LocalizeConfig, MotionPrior, TemporalConfig};
use vidloc_frames::FrameSource;
use vidloc_nn::inference::InputFrame;

use crate::run::{Localizer, Outcome, check_score, run_source};
use crate::{FrameRecord, PredictError, PredictSummary, UncertaintyRecord};

/// How `predict --model` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ForestPredictOptions {
    /// Pixels and RANSAC per frame (as `vidloc forest eval`).
    pub localize: LocalizeConfig,
    /// Seed of the per-frame draws.
    pub seed: u64,
    /// Compare against the source's ground truth (dataset sequences only).
    pub score: bool,
    /// The temporal model and its motion prior (method `SCoRe Forest + temporal`); its `lag`
    /// (`None`: offline, every pose at the end).
    pub temporal: Option<(TemporalConfig, MotionPrior)>,
}

/// The draws' seed of the frame at a source position.
type SeedOf = Box<dyn Fn(usize) -> u64 + Send>;

/// Localizes every frame of `source` with `forest`, writing the outputs of [`crate::predict`]
/// into `out` (method name `SCoRe Forest`).
pub fn predict_forest(
    forest: Arc<Forest>,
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
    let seed = options.seed;
    let seed_of: SeedOf = Box::new(move |index: usize| {
        let number = numbers.as_ref().and_then(|n: &Vec<usize>| n.get(index).copied());
        frame_seed(seed, 0, number.unwrap_or(index))
    });
    let mut stream = ForestStream::with_seeds(forest, options, seed_of)?;
    let name = stream.method().to_string();
    run_source(
        stream.localizer.as_mut(),
        name,
        source,
        out,
        options.score,
        on_record,
    )
}

/// One stream of RGB-D frames localized by a forest as they come, plain or with the temporal
/// model: what `vidloc predict --model` runs over a source and `vidloc serve` per session.
/// Frame `i` of the stream draws with [`frame_seed`]`(seed, 0, i)`.
pub struct ForestStream {
    localizer: Box<dyn Localizer>,
    /// The method's name in tables and metrics.
    method: &'static str,
}

impl ForestStream {
    /// A stream with the draws of `options.seed` (`options.score` is not used).
    pub fn new(forest: Arc<Forest>, options: &ForestPredictOptions) -> Result<ForestStream, PredictError> {
        let seed = options.seed;
        ForestStream::with_seeds(forest, options, Box::new(move |i| frame_seed(seed, 0, i)))
    }

    fn with_seeds(
        forest: Arc<Forest>,
        options: &ForestPredictOptions,
        seed: SeedOf,
    ) -> Result<ForestStream, PredictError> {
        let (localizer, method): (Box<dyn Localizer>, _) = match &options.temporal {
            None => (
                Box::new(ForestLocalizer {
                    forest,
                    localize: options.localize.clone(),
                    seed,
                    frames: 0,
                }),
                SCORE_FOREST,
            ),
            Some((config, prior)) => {
                config.validate()?;
                (
                    Box::new(temporal::TemporalLocalizer::new(
                        forest,
                        options.localize.clone(),
                        config.clone(),
                        *prior,
                        seed,
                    )),
                    SCORE_FOREST_TEMPORAL,
                )
            }
        };
        Ok(ForestStream { localizer, method })
    }

    /// The method's name in tables and metrics.
    pub fn method(&self) -> &'static str {
        self.method
    }

    /// The outcome that became due with `frame` (RGB-D; `name` names it in errors): the
    /// frame's own without the temporal model, frame `t − lag`'s with it (none before).
    pub fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError> {
        self.localizer.push(frame, name)
    }

    /// The outcomes still due at the end of the stream.
    pub fn finish(&mut self) -> Result<Vec<Outcome>, PredictError> {
        self.localizer.finish()
    }
}

/// A frame's RGB-D image, checked against the forest's training size.
fn frame_image(
    forest: &Forest,
    frame: InputFrame,
    name: &str,
    index: usize,
) -> Result<RgbdImage, PredictError> {
    let (Some(rgb), Some(depth)) = (frame.rgb, frame.depth) else {
        return Err(PredictError::Usage(format!(
            "{name} (frame {index}): no colour or no depth image; the forest needs both (RGB-D)"
        )));
    };
    let image = rgbd_image(depth, rgb)?;
    forest
        .check_frame_size(image.width(), image.height())
        .map_err(|e| PredictError::Usage(format!("{name} (frame {index}): {e}")))?;
    Ok(image)
}

struct ForestLocalizer {
    forest: Arc<Forest>,
    localize: LocalizeConfig,
    seed: SeedOf,
    frames: usize,
}

impl Localizer for ForestLocalizer {
    fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError> {
        let index = self.frames;
        self.frames += 1;
        let timestamp = frame.timestamp;
        let image = frame_image(&self.forest, frame, name, index)?;
        let seed = (self.seed)(index);
        let result = self
            .forest
            .localize(&image, &self.forest.info.camera, &self.localize, seed);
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
            timestamp,
            estimate,
            uncertainty,
        }))
    }

    fn finish(&mut self) -> Result<Vec<Outcome>, PredictError> {
        Ok(Vec::new())
    }
}
