//! What the protocol needs to know about a trained run.

use std::path::Path;

use vidloc_data::Dataset;
use vidloc_data::holdout::SelectionFrames;

use super::names::{POSENET, VIDLOC, VIDLOC_MIXTURE};
use crate::EvalError;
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
    /// The frames the run validated on under its own `data.validation` rule
    /// ([`vidloc_data::holdout::HoldOut::selection`]): held-out training frames, or, when it
    /// held nothing out, its training frames (`held_out` false); the test split only under the
    /// explicit `"test"` rule. Hyper-parameters of the derived methods are chosen on these.
    fn selection(&self, dataset: &Dataset) -> Result<SelectionFrames, EvalError>;
}
