//! `vidloc forest eval` as one call: localize a split with a trained SCoRe Forest and write the
//! shared evaluation outputs, the forest's per-frame records and its `metrics.json`. The demo
//! turns the forest's estimates into a method result through the same [`forest_method_result`].
//! With a [`TemporalConfig`] the frames keep their distinct hypotheses and the temporal model
//! chooses per sequence ([`temporal`]): the method is then `SCoRe Forest + temporal`.

pub mod temporal;

pub use vidloc_data::Split;
pub use vidloc_forest::{
    FeatureSet, ForestConfig, HypothesesConfig, LocalizeConfig, MeanShiftConfig, RansacConfig,
    TemporalConfig, TreeConfig,
};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;
use vidloc_data::Dataset;
use vidloc_eval::csv_file::write_csv;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::names::{SCORE_FOREST, SCORE_FOREST_TEMPORAL};
use vidloc_eval::{
    EvalError, MethodMetrics, MethodResult, method_result, write_scene_outputs, write_string_atomic,
};
use vidloc_forest::dataset::temporal::{localize_split_temporal, training_motion_prior};
use vidloc_forest::dataset::{SequenceEstimates, localize_split, train_on_dataset};
use vidloc_forest::model_io;
use vidloc_geometry::median;

use crate::AppError;
use crate::eval::open_dataset;
use temporal::{TemporalMetrics, temporal_method_result, write_hypotheses_csv, write_temporal_frames_csv};

/// Per-frame records of the forest in the output directory.
pub const FOREST_FRAMES_CSV: &str = "forest_frames.csv";
/// Every frame's accepted hypotheses (`--temporal` only), in the output directory.
pub const HYPOTHESES_CSV: &str = "forest_hypotheses.csv";
/// The metrics file in the output directory.
pub const METRICS_JSON: &str = "metrics.json";

/// The forest's metrics: the shared per-method metrics (readable by
/// `vidloc_eval::MetricsFile`) plus what only the forest has.
#[derive(Debug, Clone, Serialize)]
pub struct ForestMetrics {
    /// Every method's metrics, over all frames (a frame without an estimate is a failure).
    #[serde(flatten)]
    pub shared: MethodMetrics,
    /// Share of frames without an estimate, in [0, 1].
    pub fraction_without_estimate: f64,
    /// Training wall-clock time stored in the model, seconds.
    pub train_seconds: f64,
    /// Per-frame localization time (forest + RANSAC, image decoding excluded), milliseconds.
    pub test_ms_per_frame_median: f64,
    /// Mean of the same.
    pub test_ms_per_frame_mean: f64,
    /// Per-frame image decoding time, milliseconds.
    pub load_ms_per_frame_mean: f64,
    /// The temporal model's settings and counts (`--temporal` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temporal: Option<TemporalMetrics>,
}

/// `metrics.json`: scene → method → metrics, the layout of `vidloc_eval::MetricsFile`.
#[derive(Serialize)]
struct ForestMetricsFile<'a> {
    scenes: BTreeMap<&'a str, BTreeMap<&'a str, &'a ForestMetrics>>,
}

/// What [`evaluate_forest`] measured.
#[derive(Debug, Clone)]
pub struct ForestEvaluation {
    /// The dataset's name.
    pub dataset: String,
    /// The split relocalized and the output directory.
    pub split: Split,
    pub out: PathBuf,
    /// The forest's metrics on the split.
    pub metrics: ForestMetrics,
}

/// The forest's estimates on `split` of `dataset` as the method result of every evaluation.
pub fn forest_method_result(
    dataset: &Dataset,
    split: Split,
    estimates: &[SequenceEstimates],
) -> Result<MethodResult, EvalError> {
    method_result(SCORE_FOREST, dataset, split, |seq| {
        let est = estimates.iter().find(|s| s.sequence == seq.name).ok_or_else(|| {
            EvalError::Invalid(format!("the forest did not localize sequence {}", seq.name))
        })?;
        Ok::<_, EvalError>(
            est.frames
                .iter()
                .map(|f| f.result.as_ref().ok().map(|p| p.pose))
                .collect(),
        )
    })
}

/// Localize every frame of `split` of the dataset at `data` with the forest in `model` and write
/// into `out`: pose logs, `errors.csv` and figures ([`write_scene_outputs`]),
/// [`FOREST_FRAMES_CSV`] and [`METRICS_JSON`]. With `temporal`, the temporal model chooses
/// among each frame's hypotheses, with the motion prior of the dataset's training walks.
pub fn evaluate_forest(
    model: &Path,
    data: &Path,
    split: Split,
    config: &LocalizeConfig,
    temporal: Option<&TemporalConfig>,
    seed: u64,
    out: &Path,
) -> Result<ForestEvaluation, AppError> {
    let forest_error = |step| move |source| AppError::Forest { step, source };
    config.validate().map_err(forest_error("localizing with"))?;
    if let Some(t) = temporal {
        t.validate().map_err(forest_error("localizing with"))?;
    }
    let forest = model_io::load(model).map_err(forest_error("loading"))?;
    let dataset = open_dataset(data)?;
    let frames_csv = out.join(FOREST_FRAMES_CSV);
    // The method, the per-frame (localize, load) times, the temporal metrics, the CSV writer.
    type Writer<'a> = Box<dyn FnOnce(&Path) -> Result<(), EvalError> + 'a>;
    let (method, times, temporal_metrics, write_frames): (_, Vec<(f64, f64)>, _, Writer) = match temporal {
        None => {
            let estimates = localize_split(&forest, &dataset, split, config, seed)
                .map_err(forest_error("localizing with"))?;
            let times = estimates
                .iter()
                .flat_map(|s| s.frames.iter().map(|f| (f.localize_ms, f.load_ms)))
                .collect();
            let method = forest_method_result(&dataset, split, &estimates)?;
            (
                method,
                times,
                None,
                Box::new(move |p| write_frames_csv(p, &estimates)),
            )
        }
        Some(t) => {
            let prior = training_motion_prior(&dataset).map_err(forest_error("localizing with"))?;
            let sequences = localize_split_temporal(&forest, &dataset, split, config, t, &prior, seed)
                .map_err(forest_error("localizing with"))?;
            let times = sequences
                .iter()
                .flat_map(|s| s.frames.iter().map(|f| (f.localize_ms, f.load_ms)))
                .collect();
            let method = temporal_method_result(&dataset, split, &sequences)?;
            let metrics = TemporalMetrics::of(&sequences, t, &prior);
            (
                method,
                times,
                Some(metrics),
                Box::new(move |p| {
                    write_temporal_frames_csv(p, &sequences)?;
                    write_hypotheses_csv(&p.with_file_name(HYPOTHESES_CSV), &sequences)
                }),
            )
        }
    };
    if times.is_empty() {
        return Err(AppError::Invalid(format!(
            "{}: the {split} split has no frames",
            dataset.root.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|source| AppError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    write_scene_outputs(out, std::slice::from_ref(&method), &PlotStyle::detect())?;
    write_frames(&frames_csv)?;

    let shared = MethodMetrics::of(&method);
    let (localize, loads): (Vec<f64>, Vec<f64>) = times.into_iter().unzip();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let metrics = ForestMetrics {
        shared,
        fraction_without_estimate: shared.frames_without_estimate as f64 / shared.frames as f64,
        train_seconds: forest.info.train_seconds,
        test_ms_per_frame_median: median(&localize),
        test_ms_per_frame_mean: mean(&localize),
        load_ms_per_frame_mean: mean(&loads),
        temporal: temporal_metrics,
    };
    let name = if temporal.is_some() {
        SCORE_FOREST_TEMPORAL
    } else {
        SCORE_FOREST
    };
    let file = ForestMetricsFile {
        scenes: BTreeMap::from([(dataset.name.as_str(), BTreeMap::from([(name, &metrics)]))]),
    };
    let metrics_path = out.join(METRICS_JSON);
    let json = serde_json::to_string_pretty(&file).map_err(|source| EvalError::Json {
        path: metrics_path.clone(),
        source,
    })?;
    write_string_atomic(&metrics_path, &(json + "\n"))?;
    Ok(ForestEvaluation {
        dataset: dataset.name.clone(),
        split,
        out: out.to_path_buf(),
        metrics,
    })
}

impl ForestEvaluation {
    /// What `vidloc forest eval` prints: the medians and success rates over all frames, the
    /// frames without an estimate and the answered-only medians, the timings, the output folder.
    pub fn render(&self) -> String {
        let (metrics, shared) = (&self.metrics, &self.metrics.shared);
        // An all-frames median is `None` when infinite; an answered-frames one when nothing answered.
        let fmt_or = |v: Option<f64>, scale: f64, unit: &str, none: &str| {
            v.map_or(none.to_string(), |x| format!("{:.2} {unit}", x * scale))
        };
        let fmt = |v, scale, unit| fmt_or(v, scale, unit, "∞");
        let answered = |v, scale, unit| fmt_or(v, scale, unit, "n/a");
        format!(
            "{} ({} split, {} frames): median over all frames {} / {}; {:.1} % within 5 cm/5°, {:.1} % within 2 cm/2° (all frames)\n\
             no estimate for {} of {} frames ({:.1} %); over the answered frames only: median {} / {}, mean {} / {}\n\
             localization {:.1} ms/frame (median), training took {:.1} s\n\
             wrote {}\n",
            self.dataset,
            self.split,
            shared.frames,
            fmt(shared.median_translation_m, 100.0, "cm"),
            fmt(shared.median_rotation_deg, 1.0, "°"),
            shared.pct_5cm_5deg,
            shared.pct_2cm_2deg,
            shared.frames_without_estimate,
            shared.frames,
            100.0 * metrics.fraction_without_estimate,
            answered(shared.answered_median_translation_m, 100.0, "cm"),
            answered(shared.answered_median_rotation_deg, 1.0, "°"),
            answered(shared.answered_mean_translation_m, 100.0, "cm"),
            answered(shared.answered_mean_rotation_deg, 1.0, "°"),
            metrics.test_ms_per_frame_median,
            metrics.train_seconds,
            self.out.display()
        ) + &metrics
            .temporal
            .as_ref()
            .map_or(String::new(), TemporalMetrics::render)
    }
}

/// What [`train_forest`] built.
#[derive(Debug, Clone)]
pub struct ForestTraining {
    pub dataset: String,
    pub train_frames: usize,
    pub trees: usize,
    pub nodes: usize,
    pub leaves: usize,
    pub depth: usize,
    pub train_seconds: f64,
    /// The model file and its size in bytes.
    pub model: PathBuf,
    pub model_bytes: u64,
}

/// Train a forest on the training split of the dataset at `data` and write it to `model`
/// (atomically; parent directories are created).
pub fn train_forest(data: &Path, config: &ForestConfig, model: &Path) -> Result<ForestTraining, AppError> {
    let dataset = open_dataset(data)?;
    let forest = train_on_dataset(&dataset, config).map_err(|source| AppError::Forest {
        step: "training",
        source,
    })?;
    model_io::save(&forest, model).map_err(|source| AppError::Forest {
        step: "saving",
        source,
    })?;
    Ok(ForestTraining {
        dataset: dataset.name.clone(),
        train_frames: dataset.frame_count(Split::Train),
        trees: forest.trees.len(),
        nodes: forest.trees.iter().map(|t| t.nodes().len()).sum(),
        leaves: forest.trees.iter().map(|t| t.leaves().len()).sum(),
        depth: forest.trees.iter().map(|t| t.depth()).max().unwrap_or(0),
        train_seconds: forest.info.train_seconds,
        model: model.to_path_buf(),
        model_bytes: std::fs::metadata(model).map(|m| m.len()).unwrap_or(0),
    })
}

impl ForestTraining {
    /// What `vidloc forest train` prints.
    pub fn render(&self) -> String {
        format!(
            "trained {} trees on {} ({} training frames): {} nodes, {} leaves, depth {}, {:.1} s\n\
             wrote {} ({:.1} KiB)\n",
            self.trees,
            self.dataset,
            self.train_frames,
            self.nodes,
            self.leaves,
            self.depth,
            self.train_seconds,
            self.model.display(),
            self.model_bytes as f64 / 1024.0
        )
    }
}

/// One row per frame: inliers, usable pixels, why there is no estimate, timings (ms, 3 decimals).
fn write_frames_csv(path: &Path, estimates: &[SequenceEstimates]) -> Result<(), EvalError> {
    let header = [
        "sequence",
        "frame",
        "has_estimate",
        "inliers",
        "observations",
        "failure",
        "localize_ms",
        "load_ms",
    ];
    let rows = estimates.iter().flat_map(|seq| {
        seq.frames.iter().map(move |f| {
            let (has, inliers, obs, why) = match &f.result {
                Ok(p) => (
                    true,
                    p.inliers.to_string(),
                    p.observations.to_string(),
                    String::new(),
                ),
                Err(e) => (false, String::new(), String::new(), e.to_string()),
            };
            vec![
                seq.sequence.clone(),
                f.index.to_string(),
                has.to_string(),
                inliers,
                obs,
                why,
                format!("{:.3}", f.localize_ms),
                format!("{:.3}", f.load_ms),
            ]
        })
    });
    write_csv(path, &header, rows)
}
