//! `vidloc forest eval --temporal`: the forest's hypotheses per frame, one chosen per frame by
//! the temporal model ([`vidloc_forest::temporal`]), as the method `SCoRe Forest + temporal`,
//! with per-frame records of what was chosen and the model's own metrics.

use std::path::Path;

use serde::Serialize;
use vidloc_data::{Dataset, Split};
use vidloc_eval::csv_file::write_csv;
use vidloc_eval::protocol::names::{SCORE_FOREST, SCORE_FOREST_TEMPORAL};
use vidloc_eval::{EvalError, MethodResult, method_result};
use vidloc_forest::dataset::temporal::{TemporalFrame, TemporalSequence};
use vidloc_forest::{MotionPrior, TemporalConfig, TemporalSource};
use vidloc_geometry::CamToWorld;

/// What only the temporal forest has in `metrics.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TemporalMetrics {
    /// The model's settings.
    pub config: TemporalConfig,
    /// The motion prior learned from the training walks.
    pub motion_prior: MotionPrior,
    /// Frames whose chosen hypothesis is not RANSAC's winner.
    pub frames_choosing_a_runner_up: usize,
    /// Frames bridged by interpolation.
    pub frames_bridged: usize,
    /// Frames where RANSAC had an accepted pose but the model chose none (and bridged none).
    pub frames_dropped: usize,
    /// Mean accepted hypotheses per frame.
    pub mean_hypotheses: f64,
}

impl TemporalMetrics {
    /// The counts over `sequences`.
    pub fn of(
        sequences: &[TemporalSequence],
        config: &TemporalConfig,
        prior: &MotionPrior,
    ) -> TemporalMetrics {
        let frames = || sequences.iter().flat_map(|s| &s.frames);
        let count = |f: &dyn Fn(&TemporalFrame) -> bool| frames().filter(|x| f(x)).count();
        let n = frames().count();
        TemporalMetrics {
            config: config.clone(),
            motion_prior: *prior,
            frames_choosing_a_runner_up: count(&|f| match f.estimate.source {
                TemporalSource::Chosen(h) => h > 0 || f.hypotheses.best.is_err(),
                _ => false,
            }),
            frames_bridged: count(&|f| f.estimate.source == TemporalSource::Bridged),
            frames_dropped: count(&|f| f.estimate.pose.is_none() && f.hypotheses.best.is_ok()),
            mean_hypotheses: frames().map(|f| f.hypotheses.accepted().count()).sum::<usize>() as f64
                / n.max(1) as f64,
        }
    }
}

impl TemporalMetrics {
    /// The line `vidloc forest eval --temporal` adds.
    pub fn render(&self) -> String {
        let lag = self
            .config
            .lag
            .map_or("offline (Viterbi)".to_string(), |l| format!("lag {l}"));
        format!(
            "temporal ({lag}; motion prior {:.3} m and {:.2}° per frame from the training walks): \
             {:.1} hypotheses per frame, {} frames chose a runner-up, {} bridged, {} dropped\n",
            self.motion_prior.translation_m,
            self.motion_prior.rotation_deg,
            self.mean_hypotheses,
            self.frames_choosing_a_runner_up,
            self.frames_bridged,
            self.frames_dropped
        )
    }
}

/// The temporal choices on `split` of `dataset` as a method result.
pub fn temporal_method_result(
    dataset: &Dataset,
    split: Split,
    sequences: &[TemporalSequence],
) -> Result<MethodResult, EvalError> {
    result_of(SCORE_FOREST_TEMPORAL, dataset, split, sequences, |f| {
        f.estimate.pose
    })
}

/// RANSAC's winners of the same pass as the plain forest's method result (the winner is the
/// pose the plain forest gives, bit for bit).
pub fn winners_method_result(
    dataset: &Dataset,
    split: Split,
    sequences: &[TemporalSequence],
) -> Result<MethodResult, EvalError> {
    result_of(SCORE_FOREST, dataset, split, sequences, |f| {
        f.hypotheses.best.as_ref().ok().map(|p| p.pose)
    })
}

fn result_of(
    name: &str,
    dataset: &Dataset,
    split: Split,
    sequences: &[TemporalSequence],
    pose: impl Fn(&TemporalFrame) -> Option<CamToWorld>,
) -> Result<MethodResult, EvalError> {
    method_result(name, dataset, split, |seq| {
        let est = sequences.iter().find(|s| s.sequence == seq.name).ok_or_else(|| {
            EvalError::Invalid(format!(
                "the temporal forest did not localize sequence {}",
                seq.name
            ))
        })?;
        Ok::<_, EvalError>(est.frames.iter().map(&pose).collect())
    })
}

/// One row per frame: what was chosen (`chosen`, `bridged`, `none`) and which hypothesis, how
/// many there were, RANSAC's winner's inliers or why it had none, timings (ms, 3 decimals).
pub fn write_temporal_frames_csv(path: &Path, sequences: &[TemporalSequence]) -> Result<(), EvalError> {
    let header = [
        "sequence",
        "frame",
        "has_estimate",
        "source",
        "hypothesis",
        "hypotheses",
        "chosen_inliers",
        "best_inliers",
        "observations",
        "failure",
        "localize_ms",
        "load_ms",
    ];
    let rows = sequences.iter().flat_map(|seq| {
        seq.frames.iter().map(move |f| {
            let accepted: Vec<_> = f.hypotheses.accepted().collect();
            let (source, hypothesis, chosen_inliers) = match f.estimate.source {
                TemporalSource::Chosen(h) => ("chosen", h.to_string(), accepted[h].inliers.to_string()),
                TemporalSource::Bridged => ("bridged", String::new(), String::new()),
                TemporalSource::None => ("none", String::new(), String::new()),
            };
            let (best, obs, why) = match &f.hypotheses.best {
                Ok(p) => (p.inliers.to_string(), p.observations.to_string(), String::new()),
                Err(e) => (String::new(), String::new(), e.to_string()),
            };
            vec![
                seq.sequence.clone(),
                f.index.to_string(),
                f.estimate.pose.is_some().to_string(),
                source.to_string(),
                hypothesis,
                accepted.len().to_string(),
                chosen_inliers,
                best,
                obs,
                why,
                format!("{:.3}", f.localize_ms),
                format!("{:.3}", f.load_ms),
            ]
        })
    });
    write_csv(path, &header, rows)
}

/// Every accepted hypothesis of every frame: `kind` is `winner` (RANSAC's), `runner_up` or
/// `tracked` (from the previous frame), `chosen` whether the temporal model took it; the pose
/// camera-to-world as position and `w x y z` quaternion.
pub fn write_hypotheses_csv(path: &Path, sequences: &[TemporalSequence]) -> Result<(), EvalError> {
    let header = [
        "sequence",
        "frame",
        "hypothesis",
        "kind",
        "chosen",
        "inliers",
        "observations",
        "tx",
        "ty",
        "tz",
        "qw",
        "qx",
        "qy",
        "qz",
    ];
    let rows = sequences.iter().flat_map(|seq| {
        seq.frames.iter().flat_map(move |f| {
            let h = &f.hypotheses;
            let kinds = h
                .best
                .iter()
                .map(|_| "winner")
                .chain(h.alternatives.iter().map(|_| "runner_up"))
                .chain(h.tracked.iter().map(|_| "tracked"));
            h.accepted().zip(kinds).enumerate().map(move |(i, (p, kind))| {
                let t = p.pose.0.translation;
                let q = p.pose.0.rotation.to_wxyz();
                let mut row = vec![
                    seq.sequence.clone(),
                    f.index.to_string(),
                    i.to_string(),
                    kind.to_string(),
                    (f.estimate.source == TemporalSource::Chosen(i)).to_string(),
                    p.inliers.to_string(),
                    p.observations.to_string(),
                ];
                row.extend(t.iter().chain(&q).map(|x| format!("{x:.6}")));
                row
            })
        })
    });
    write_csv(path, &header, rows)
}
