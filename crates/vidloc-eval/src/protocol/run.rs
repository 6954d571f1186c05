//! What the protocol needs to know about a trained run.

use std::path::Path;

use vidloc_data::{Dataset, Sequence};

use super::names::{POSENET, VIDLOC, VIDLOC_MIXTURE};
use crate::pipeline::{McSampler, MixtureModel, PoseRegressor};

/// The kind of a trained run, which decides the methods it yields.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunKind {
    /// A per-frame regressor with dropout: PoseNet, Bayesian PoseNet, smoothing baseline.
    PoseNet,
    /// A sequence model: VidLoc.
    VidLoc,
    /// A sequence model with a mixture-density output: VidLoc (mixture) and its calibration.
    VidLocMixture,
}

impl RunKind {
    /// The table column of the run's own output.
    pub fn method_name(self) -> &'static str {
        match self {
            RunKind::PoseNet => POSENET,
            RunKind::VidLoc => VIDLOC,
            RunKind::VidLocMixture => VIDLOC_MIXTURE,
        }
    }

    /// Whether the run reads clips, so that a window length applies to it.
    pub fn is_sequence(self) -> bool {
        self != RunKind::PoseNet
    }
}

/// A trained run as the protocol sees it: a pose regressor that can also draw MC-dropout
/// samples and (for [`RunKind::VidLocMixture`]) give mixtures.
pub trait TrainedRun: PoseRegressor + McSampler + MixtureModel {
    /// Where the run lives (for messages).
    fn dir(&self) -> &Path;
    /// What the run is.
    fn kind(&self) -> RunKind;
    /// The training sequences the run did not train on (its validation sequences) and `true`,
    /// or, when it trained on all of them, every training sequence and `false`. Hyper-parameters
    /// of the derived methods are chosen on these, never on the test split.
    fn selection_sequences<'a>(&self, dataset: &'a Dataset) -> (Vec<&'a Sequence>, bool);
}

/// The sequence names, comma separated.
pub(crate) fn names(seqs: &[&Sequence]) -> Vec<String> {
    seqs.iter().map(|s| s.name.clone()).collect()
}
