//! The loop of `vidloc predict`: frames from a [`FrameSource`] through a [`Relocalizer`] into
//! the output files, record by record.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use vidloc_eval::plots::{PlotStyle, plot_estimated_axes, plot_estimated_top_view};
use vidloc_eval::protocol::names;
use vidloc_eval::tum::TUM_HEADER;
use vidloc_eval::{MethodMetrics, MethodResult, MetricsFile, sequence_result, write_scene_outputs};
use vidloc_frames::FrameSource;
use vidloc_geometry::CamToWorld;
use vidloc_nn::config::ModelKind;
use vidloc_nn::inference::{Estimate, InputFrame, Relocalizer, StreamOptions, TrainedModel};

use crate::growing::GrowingFile;
use crate::outputs::{AXES_PLOT, FRAMES_FILE, METRICS_FILE, POSES_FILE, SCORE_DIR, TOP_VIEW_PLOT};
use crate::{FrameRecord, PredictError, UncertaintyRecord};

/// How `predict` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictOptions {
    /// Lag, window and MC dropout of the relocalizer.
    pub stream: StreamOptions,
    /// The offline sequence protocol of `vidloc eval` instead of streaming.
    pub offline: bool,
    /// Compare against the source's ground truth (dataset sequences only).
    pub score: bool,
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct PredictSummary {
    /// Frames read.
    pub frames: usize,
    /// Frames with an estimate.
    pub estimated: usize,
    /// Wall time of the whole run (decoding included), seconds.
    pub seconds: f64,
    /// Per-step compute time, milliseconds, median and 99th percentile (decode excluded).
    pub compute_ms_p50: f64,
    pub compute_ms_p99: f64,
    /// With `--score`: the method's name and metrics.
    pub score: Option<(String, MethodMetrics)>,
    /// Files written, relative to the output directory.
    pub written: Vec<PathBuf>,
}

/// The column name `vidloc eval` gives the run's output (its base name with the run's input
/// mode, [`names::with_input`]).
pub fn method_name(model: &TrainedModel, mc_samples: usize) -> String {
    let base = match (model.config().model.kind, mc_samples > 0) {
        (ModelKind::PoseNet, false) => names::POSENET,
        (ModelKind::PoseNet, true) => names::BAYESIAN_POSENET,
        (ModelKind::VidLoc, _) => names::VIDLOC,
        (ModelKind::VidLocMdn, _) => names::VIDLOC_MIXTURE,
    };
    names::with_input(base, Some(model.config().data.input))
}

/// A frame read but not yet estimated.
struct Pending {
    index: usize,
    name: String,
    truth: Option<CamToWorld>,
}

/// One frame's outcome, whatever method produced it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Index of the frame in the source.
    pub frame: usize,
    /// Seconds.
    pub timestamp: f64,
    /// The pose; `None`: no estimate.
    pub estimate: Option<CamToWorld>,
    pub uncertainty: UncertaintyRecord,
}

impl Outcome {
    /// The outcome of a network's estimate.
    pub fn of(e: &Estimate) -> Outcome {
        Outcome {
            frame: e.frame,
            timestamp: e.timestamp,
            estimate: Some(e.pose),
            uncertainty: UncertaintyRecord::of(&e.uncertainty),
        }
    }
}

/// What turns frames into outcomes, in frame order: a trained network's relocalizer, or a
/// SCoRe Forest.
pub(crate) trait Localizer: Send {
    /// The outcome that became due with `frame`, read from `name` (none while a lag holds it
    /// back).
    fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError>;
    /// The outcomes still due at the end of the source.
    fn finish(&mut self) -> Result<Vec<Outcome>, PredictError>;
}

impl Localizer for Relocalizer {
    fn push(&mut self, frame: InputFrame, name: &str) -> Result<Option<Outcome>, PredictError> {
        // The relocalizer knows the frame by its index only; the file (or stream frame) is named
        // here.
        let estimate = Relocalizer::push(self, &frame).map_err(|e| match e {
            vidloc_nn::inference::InferenceError::Usage(reason) => {
                PredictError::Usage(format!("{name}: {reason}"))
            }
            other => other.into(),
        })?;
        Ok(estimate.as_ref().map(Outcome::of))
    }
    fn finish(&mut self) -> Result<Vec<Outcome>, PredictError> {
        Ok(Relocalizer::finish(self)?.iter().map(Outcome::of).collect())
    }
}

/// Runs `model` over `source`, writing `poses.txt` and `frames.jsonl` into `out` as the
/// estimates come (each line flushed; the files carry a `.partial` suffix until the source
/// ends), then, with `options.score`, the metrics and `vidloc eval`'s per-sequence outputs.
/// `on_record` sees every record as soon as it is written (for `--format jsonl` and progress).
pub fn predict(
    model: Arc<TrainedModel>,
    source: FrameSource,
    out: &Path,
    options: &PredictOptions,
    on_record: &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
) -> Result<PredictSummary, PredictError> {
    check_score(&source, options.score)?;
    let name = method_name(&model, options.stream.mc_samples);
    let mut relocalizer = if options.offline {
        Relocalizer::offline(model, options.stream)?
    } else {
        Relocalizer::streaming(model, options.stream)?
    };
    run_source(&mut relocalizer, name, source, out, options.score, on_record)
}

/// `--score` needs ground truth.
pub(crate) fn check_score(source: &FrameSource, score: bool) -> Result<(), PredictError> {
    if score && source.sequence.is_none() {
        return Err(PredictError::Usage(format!(
            "--score needs a dataset sequence with ground truth; the input is a {}",
            source.description
        )));
    }
    Ok(())
}

/// The loop shared by every method: frames from `source` through `localizer` into the output
/// files, then the score of the method named `name`.
pub(crate) fn run_source(
    localizer: &mut dyn Localizer,
    name: String,
    mut source: FrameSource,
    out: &Path,
    score: bool,
    on_record: &mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
) -> Result<PredictSummary, PredictError> {
    let sequence = source.sequence.take();
    std::fs::create_dir_all(out).map_err(|e| PredictError::io(out, e))?;
    crate::outputs::remove_old_outputs(out)?;
    let mut poses = GrowingFile::create(&out.join(POSES_FILE))?;
    poses.line(TUM_HEADER)?;
    let mut records = GrowingFile::create(&out.join(FRAMES_FILE))?;
    let mut sink = Sink {
        pending: VecDeque::new(),
        estimates: Vec::new(),
        timestamps: Vec::new(),
        compute_ms: Vec::new(),
        poses: &mut poses,
        records: &mut records,
        on_record,
    };
    let start = Instant::now();
    let mut frames = 0;
    for frame in source.by_ref() {
        let frame = frame?;
        let input = InputFrame {
            rgb: frame.rgb,
            depth: frame.depth,
            timestamp: frame.timestamp,
        };
        let step = Instant::now();
        let outcome = localizer.push(input, &frame.name)?;
        let ms = step.elapsed().as_secs_f64() * 1e3;
        sink.pending.push_back(Pending {
            index: frame.index,
            name: frame.name,
            truth: frame.truth,
        });
        sink.compute_ms.push(ms);
        frames += 1;
        if let Some(o) = outcome {
            sink.emit(&o, ms)?;
        }
    }
    let step = Instant::now();
    let rest = localizer.finish()?;
    let ms = step.elapsed().as_secs_f64() * 1e3;
    for o in &rest {
        sink.emit(o, ms)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    if frames == 0 {
        return Err(PredictError::Usage(format!(
            "{} has no frames",
            source.description
        )));
    }
    let mut compute_ms = std::mem::take(&mut sink.compute_ms);
    let estimates = std::mem::take(&mut sink.estimates);
    let timestamps = std::mem::take(&mut sink.timestamps);
    poses.finish()?;
    records.finish()?;
    let mut written = vec![PathBuf::from(POSES_FILE), PathBuf::from(FRAMES_FILE)];
    let style = PlotStyle::detect();
    let score = match (&sequence, score) {
        (Some(seq), true) => {
            let result = MethodResult {
                method: name.clone(),
                sequences: vec![sequence_result(seq, &estimates)?],
            };
            let outputs = write_scene_outputs(&out.join(SCORE_DIR), std::slice::from_ref(&result), &style)?;
            written.extend(outputs.pose_logs.iter().map(|p| Path::new(SCORE_DIR).join(p)));
            written.push(Path::new(SCORE_DIR).join(&outputs.errors_csv));
            written.extend(outputs.plots.iter().map(|(p, _)| Path::new(SCORE_DIR).join(p)));
            let mut metrics = MetricsFile::default();
            metrics.add_scene(&seq.name, std::slice::from_ref(&result));
            metrics.write(&out.join(METRICS_FILE))?;
            written.push(PathBuf::from(METRICS_FILE));
            Some((name, MethodMetrics::of(&result)))
        }
        _ => {
            let title = sequence
                .as_ref()
                .map_or("estimated trajectory", |s| s.name.as_str());
            let estimated: Vec<(f64, CamToWorld)> = estimates
                .iter()
                .zip(&timestamps)
                .filter_map(|(e, &t)| e.map(|e| (t, e)))
                .collect();
            let poses: Vec<CamToWorld> = estimated.iter().map(|(_, p)| *p).collect();
            plot_estimated_top_view(&out.join(TOP_VIEW_PLOT), title, &name, &poses, &style)?;
            plot_estimated_axes(&out.join(AXES_PLOT), title, &name, &estimated, &style)?;
            written.extend([PathBuf::from(TOP_VIEW_PLOT), PathBuf::from(AXES_PLOT)]);
            None
        }
    };
    compute_ms.sort_by(f64::total_cmp);
    Ok(PredictSummary {
        frames,
        estimated: estimates.iter().filter(|e| e.is_some()).count(),
        seconds,
        compute_ms_p50: percentile(&compute_ms, 0.5),
        compute_ms_p99: percentile(&compute_ms, 0.99),
        score,
        written,
    })
}

/// Nearest-rank percentile of sorted values (NaN when empty).
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let rank = (q * sorted.len() as f64).ceil() as usize;
    sorted[rank.clamp(1, sorted.len()) - 1]
}

/// Where estimates go as they come.
struct Sink<'a> {
    pending: VecDeque<Pending>,
    /// Per frame in order: the estimate (kept for the score and the figures).
    estimates: Vec<Option<CamToWorld>>,
    /// Per frame in order: its timestamp.
    timestamps: Vec<f64>,
    compute_ms: Vec<f64>,
    poses: &'a mut GrowingFile,
    records: &'a mut GrowingFile,
    on_record: &'a mut dyn FnMut(&FrameRecord) -> std::io::Result<()>,
}

impl Sink<'_> {
    fn emit(&mut self, outcome: &Outcome, ms: f64) -> Result<(), PredictError> {
        let pending = self
            .pending
            .pop_front()
            .expect("every outcome is of a frame read before");
        debug_assert_eq!(pending.index, outcome.frame, "outcomes come in frame order");
        let record = FrameRecord::of(outcome, pending.name, pending.truth.as_ref(), ms);
        if let Some(line) = record.tum_line() {
            self.poses.line(&line)?;
        }
        self.records.line(&record.to_json_line())?;
        self.estimates.push(record.estimate);
        self.timestamps.push(record.timestamp);
        (self.on_record)(&record).map_err(|e| PredictError::io(Path::new("<stdout>"), e))?;
        Ok(())
    }
}
