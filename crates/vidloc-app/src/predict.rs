//! `vidloc predict` as one call: load a trained run or a SCoRe Forest model, open the frames
//! (folder, list, sequence, video, standard input) the way the model needs them, apply it with a
//! progress bar, and hand every record to the caller (who may print it). The work is
//! [`vidloc_predict::predict`] / [`vidloc_predict::predict_forest`].

pub use vidloc_data::image::DecodeLimits;
pub use vidloc_frames::SourceOptions;
pub use vidloc_nn::inference::StreamOptions;
pub use vidloc_predict::{FrameRecord, PredictOptions, PredictSummary};

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use vidloc_forest::{LocalizeConfig, TemporalConfig};
use vidloc_nn::Device;
use vidloc_nn::inference::TrainedModel;
use vidloc_predict::{ForestPredictOptions, predict, predict_forest};

use crate::AppError;

/// The model applied.
pub enum Model {
    /// A run directory written by `vidloc train`, on this device.
    Run { dir: PathBuf, device: Device },
    /// A SCoRe Forest model file written by `vidloc forest train` (RGB-D frames).
    Forest {
        path: PathBuf,
        localize: LocalizeConfig,
        /// The temporal model (its `lag`: `None` offline) and a dataset whose training walks
        /// give its motion prior (`None`: the prior the model recorded when it was trained).
        temporal: Option<(TemporalConfig, Option<PathBuf>)>,
    },
}

/// Everything `vidloc predict` needs.
pub struct PredictRequest {
    pub model: Model,
    /// Frames: a folder, an image, a list file, a dataset sequence, an MP4 video or `-`.
    pub input: PathBuf,
    /// Output directory.
    pub out: PathBuf,
    /// How sources without their own say are read (fps, timestamps, raw size, depth scale); the
    /// colour/depth choice and the lens come from the model.
    pub source: SourceOptions,
    /// Largest image decoded (pixels).
    pub max_pixels: u64,
    /// Streaming (lag, window, MC samples, seed) for a run; the seed also seeds a forest's draws.
    pub stream: StreamOptions,
    /// The offline protocol of `vidloc eval` instead of streaming.
    pub offline: bool,
    /// Compare with the ground truth of a dataset sequence.
    pub score: bool,
}

/// What the run did, and the source it read.
pub struct Prediction {
    pub summary: PredictSummary,
    /// The source, in words (e.g. `folder /data/frames (120 images)`).
    pub source: String,
}

/// Applies the model to every frame of the input; `on_record` sees each record as it is written.
pub fn run_predict(
    request: PredictRequest,
    on_record: &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
) -> Result<Prediction, AppError> {
    DecodeLimits {
        max_pixels: request.max_pixels,
    }
    .set_for_process();
    if let Some((w, h)) = request.source.raw
        && u64::from(w) * u64::from(h) > request.max_pixels
    {
        return Err(AppError::Invalid(format!(
            "--raw {w}x{h}: frames of {} pixels are over --max-pixels {}",
            u64::from(w) * u64::from(h),
            request.max_pixels
        )));
    }
    match request.model {
        Model::Run { ref dir, ref device } => {
            let model = TrainedModel::load(dir, device).map_err(|source| AppError::LoadRun {
                path: dir.clone(),
                source,
            })?;
            let input = model.config().data.input;
            let source_options = SourceOptions {
                load_color: input.uses_color(),
                load_depth: input.uses_depth(),
                lens: model.lens().copied(),
                ..request.source.clone()
            };
            let options = PredictOptions {
                stream: request.stream,
                offline: request.offline,
                score: request.score,
            };
            with_source(&request.input, &source_options, on_record, |source, on_record| {
                predict(Arc::new(model), source, &request.out, &options, on_record)
            })
        }
        Model::Forest {
            ref path,
            ref localize,
            ref temporal,
        } => {
            let forest = vidloc_forest::model_io::load(path)
                .map(Arc::new)
                .map_err(|source| AppError::Forest {
                    step: "loading",
                    source,
                })?;
            let temporal = match temporal {
                None if request.stream.lag != 0 || request.offline => {
                    return Err(AppError::Invalid(
                        "--lag and --offline apply to a forest only with --temporal".into(),
                    ));
                }
                None => None,
                Some((config, motion_from)) => Some((
                    config.clone(),
                    motion_prior(path, &forest, motion_from.as_deref())?,
                )),
            };
            let options = ForestPredictOptions {
                localize: localize.clone(),
                seed: request.stream.seed,
                score: request.score,
                temporal,
            };
            let source_options = SourceOptions {
                load_color: true,
                load_depth: true,
                lens: None,
                ..request.source.clone()
            };
            with_source(&request.input, &source_options, on_record, |source, on_record| {
                predict_forest(forest.clone(), source, &request.out, &options, on_record)
            })
        }
    }
}

/// The temporal forest's motion prior: from the training walks of the dataset at `data`, or
/// the one the model at `path` recorded.
fn motion_prior(
    path: &Path,
    forest: &vidloc_forest::Forest,
    data: Option<&Path>,
) -> Result<vidloc_forest::MotionPrior, AppError> {
    let Some(data) = data else {
        return forest.info.motion.ok_or_else(|| {
            AppError::Invalid(format!(
                "{}: the model records no motion prior (trained by an older vidloc, or on frames \
                 without walks): pass --motion-from DIR, a dataset whose training walks give it",
                path.display()
            ))
        });
    };
    let dataset = crate::eval::open_dataset(data)?;
    vidloc_forest::dataset::temporal::training_motion_prior(&dataset).map_err(|source| AppError::Forest {
        step: "learning the motion prior of",
        source,
    })
}

/// Opens the frames and runs `apply` over them with the one progress bar (frames/s in its
/// message; a stream's length grows with it).
fn with_source(
    input: &Path,
    options: &SourceOptions,
    on_record: &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
    apply: impl FnOnce(
        vidloc_frames::FrameSource,
        &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
    ) -> Result<PredictSummary, vidloc_predict::PredictError>,
) -> Result<Prediction, AppError> {
    let source = vidloc_frames::open(input, options)?;
    let description = source.description.clone();
    let stream = source.len().is_none();
    let bar = vidloc_data::progress::bar(source.len().unwrap_or(0) as u64, "predicting");
    let started = Instant::now();
    let mut counted = |r: &FrameRecord| -> std::io::Result<()> {
        if stream {
            bar.inc_length(1);
        }
        bar.inc(1);
        if bar.position().is_multiple_of(10) {
            let rate = bar.position() as f64 / started.elapsed().as_secs_f64().max(1e-9);
            bar.set_message(format!("predicting, {rate:.1} frames/s"));
        }
        on_record(r)
    };
    let summary = apply(source, &mut counted)?;
    bar.finish_and_clear();
    Ok(Prediction {
        summary,
        source: description,
    })
}
