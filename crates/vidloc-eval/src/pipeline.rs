//! The paper's evaluation protocol over models seen only through small traits, so that the CLI
//! can plug in the networks (and tests can plug in toy models) without this crate depending on
//! the deep-learning stack:
//!
//! * [`PoseRegressor`]: one pose per frame (PoseNet: windows of one frame; VidLoc: clips of `T`);
//! * [`McSampler`]: Monte-Carlo dropout samples per frame (Bayesian PoseNet);
//! * [`MixtureModel`]: per-frame position mixtures (VidLoc with the mixture-density head).
//!
//! The smoothing baseline chooses its λ on predictions for the **training** split (never the
//! test split), and the window-length study evaluates every length on the same frames.

use vidloc_data::{Dataset, Sequence, Split};
use vidloc_geometry::CamToWorld;

use crate::bayesian::McEstimate;
use crate::smoothing::{LambdaSearch, select_lambdas, smooth_method};
use crate::uncertainty::{FrameMixture, MixtureComponent};
use crate::window::{usable_lengths, window_study};
use crate::{EvalError, MethodResult, SequenceResult, WindowRow, method_result};

/// A model that gives one pose per frame of a sequence.
pub trait PoseRegressor {
    /// Poses for every frame of `seq`, in order, from clips of `window` frames (`None`: the
    /// model's own clip length).
    fn predict(&self, seq: &Sequence, window: Option<usize>) -> Result<Vec<CamToWorld>, EvalError>;
}

/// A model that draws `n` stochastic (dropout) poses per frame and aggregates them (e.g. with
/// [`aggregate_samples`](crate::bayesian::aggregate_samples)).
pub trait McSampler {
    /// The aggregate of `n` samples for every frame of `seq`, in order.
    fn mc_dropout(&self, seq: &Sequence, n: usize, seed: u64) -> Result<Vec<McEstimate>, EvalError>;
}

/// A model that gives a mixture over the camera position per frame (metres).
pub trait MixtureModel {
    /// The components for every frame of `seq`, in order.
    fn mixtures(&self, seq: &Sequence) -> Result<Vec<Vec<MixtureComponent>>, EvalError>;
}

fn check_len<T>(seq: &Sequence, v: &[T], what: &str) -> Result<(), EvalError> {
    if v.len() == seq.frames.len() {
        Ok(())
    } else {
        Err(EvalError::Invalid(format!(
            "{what}: {} results for the {} frames of sequence {}",
            v.len(),
            seq.frames.len(),
            seq.name
        )))
    }
}

/// A regressor's results on `split`.
pub fn regress(
    name: &str,
    model: &dyn PoseRegressor,
    dataset: &Dataset,
    split: Split,
    window: Option<usize>,
) -> Result<MethodResult, EvalError> {
    method_result(name, dataset, split, |seq| {
        let poses = model.predict(seq, window)?;
        check_len(seq, &poses, name)?;
        Ok::<_, EvalError>(poses.into_iter().map(Some).collect())
    })
}

/// The per-frame MC-dropout aggregates of one sequence, by sequence name.
pub type SequenceSpread = (String, Vec<McEstimate>);

/// Bayesian PoseNet on the test split: the aggregate of `n` MC-dropout samples per frame, and
/// the per-frame spread.
pub fn bayesian(
    name: &str,
    model: &dyn McSampler,
    dataset: &Dataset,
    n: usize,
    seed: u64,
) -> Result<(MethodResult, Vec<SequenceSpread>), EvalError> {
    let mut spread = Vec::new();
    let result = method_result(name, dataset, Split::Test, |seq| {
        let est = model.mc_dropout(seq, n, seed)?;
        check_len(seq, &est, name)?;
        let poses = est.iter().map(|e| Some(e.pose)).collect();
        spread.push((seq.name.clone(), est));
        Ok::<_, EvalError>(poses)
    })?;
    Ok((result, spread))
}

/// The smoothing baseline: λ chosen on `selection` (a per-frame method's predictions on the
/// training split), then applied to that method's test results.
pub fn smoothing_baseline(
    name: &str,
    test: &MethodResult,
    selection: &[SequenceResult],
    grid: &[f64],
) -> Result<(MethodResult, LambdaSearch), EvalError> {
    let search = select_lambdas(selection, grid)?;
    Ok((smooth_method(test, search.chosen, name)?, search))
}

/// The window-length study on the test split: lengths some test sequence is too short for are
/// dropped with a note; every other length is evaluated on all test frames.
pub fn window_lengths(
    model: &dyn PoseRegressor,
    dataset: &Dataset,
    lengths: &[usize],
    mut progress: impl FnMut(usize),
) -> Result<(Vec<WindowRow>, Vec<String>), EvalError> {
    let seq_lens: Vec<usize> = dataset.sequences(Split::Test).map(|s| s.frames.len()).collect();
    let (keep, notes) = usable_lengths(lengths, &seq_lens);
    let mut results = Vec::new();
    for t in keep {
        results.push((
            t,
            regress(&format!("T={t}"), model, dataset, Split::Test, Some(t))?,
        ));
        progress(t);
    }
    Ok((window_study(&results)?, notes))
}

/// Per-frame mixtures of the test split with their ground truth.
pub fn mixtures(model: &dyn MixtureModel, dataset: &Dataset) -> Result<Vec<FrameMixture>, EvalError> {
    mixtures_of(model, dataset.sequences(Split::Test))
}

/// Per-frame mixtures of `sequences` (e.g. held-out training sequences, to fit a σ scale on).
pub fn mixtures_of<'a>(
    model: &dyn MixtureModel,
    sequences: impl IntoIterator<Item = &'a Sequence>,
) -> Result<Vec<FrameMixture>, EvalError> {
    let mut out = Vec::new();
    for seq in sequences {
        let m = model.mixtures(seq)?;
        check_len(seq, &m, "mixture")?;
        for (f, components) in seq.frames.iter().zip(m) {
            out.push(FrameMixture {
                sequence: seq.name.clone(),
                index: f.index,
                timestamp: f.timestamp,
                truth: f.pose.position(),
                components,
            });
        }
    }
    Ok(out)
}
