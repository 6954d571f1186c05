//! A trained network as `vidloc-eval`'s protocol sees it.

use std::path::{Path, PathBuf};

use vidloc_data::holdout::{HoldOut, SelectionFrames};
use vidloc_data::image::InputMode;
use vidloc_data::{Dataset, Sequence};
use vidloc_eval::EvalError;
use vidloc_eval::bayesian::{McEstimate, aggregate_samples};
use vidloc_eval::pipeline::{McSampler, MixtureModel, PoseRegressor};
use vidloc_eval::protocol::{RunKind, TrainedRun};
use vidloc_eval::uncertainty::MixtureComponent;
use vidloc_geometry::CamToWorld;
use vidloc_nn::Device;
use vidloc_nn::config::ModelKind;
use vidloc_nn::inference::TrainedModel;

use crate::AppError;

/// A trained run ready for inference.
pub struct LoadedRun {
    /// Run directory.
    pub dir: PathBuf,
    /// The model.
    pub model: TrainedModel,
}

impl LoadedRun {
    /// Load `run_dir` on `device`.
    pub fn load(run_dir: &Path, device: &Device) -> Result<LoadedRun, AppError> {
        let model = TrainedModel::load(run_dir, device).map_err(|source| AppError::LoadRun {
            path: run_dir.to_path_buf(),
            source,
        })?;
        Ok(LoadedRun {
            dir: run_dir.to_path_buf(),
            model,
        })
    }

    /// The network kind of the run.
    pub fn model_kind(&self) -> ModelKind {
        self.model.config().model.kind
    }
}

impl TrainedRun for LoadedRun {
    fn dir(&self) -> &Path {
        &self.dir
    }

    fn kind(&self) -> RunKind {
        match self.model_kind() {
            ModelKind::PoseNet => RunKind::PoseNet,
            ModelKind::VidLoc => RunKind::VidLoc,
            ModelKind::VidLocMdn => RunKind::VidLocMixture,
        }
    }

    /// The run's own `data.validation` rule applied to `dataset`, as training applied it
    /// (`vidloc_nn::train::samples` calls the same [`HoldOut::new`]); its warning, if any, is
    /// printed.
    fn input(&self) -> Option<InputMode> {
        Some(self.model.config().data.input)
    }

    fn selection(&self, dataset: &Dataset) -> Result<SelectionFrames, EvalError> {
        let hold_out = HoldOut::new(dataset, &self.model.config().data.validation)
            .map_err(|e| EvalError::model(format!("the validation frames of {}", self.dir.display()), e))?;
        if let Some(warning) = &hold_out.warning {
            eprintln!("{warning}");
        }
        Ok(hold_out.selection(dataset))
    }
}

impl PoseRegressor for LoadedRun {
    fn predict(&self, seq: &Sequence, window: Option<usize>) -> Result<Vec<CamToWorld>, EvalError> {
        match window {
            None => self.model.predict_sequence(seq),
            Some(t) => self.model.predict_sequence_with_window(seq, t),
        }
        .map_err(|e| EvalError::model(format!("predicting sequence {}", seq.name), e))
    }
}

impl McSampler for LoadedRun {
    fn mc_dropout(&self, seq: &Sequence, n: usize, seed: u64) -> Result<Vec<McEstimate>, EvalError> {
        let samples = self
            .model
            .mc_dropout(seq, n, seed)
            .map_err(|e| EvalError::model(format!("MC dropout on sequence {}", seq.name), e))?;
        samples
            .iter()
            .zip(&seq.frames)
            .map(|(poses, frame)| {
                aggregate_samples(poses).ok_or_else(|| {
                    EvalError::Invalid(format!(
                        "no MC-dropout sample for {} frame {}",
                        seq.name, frame.index
                    ))
                })
            })
            .collect()
    }
}

impl MixtureModel for LoadedRun {
    fn mixtures(&self, seq: &Sequence) -> Result<Vec<Vec<MixtureComponent>>, EvalError> {
        let frames = self
            .model
            .mixture_sequence(seq)
            .map_err(|e| EvalError::model(format!("mixtures of sequence {}", seq.name), e))?;
        Ok(frames
            .into_iter()
            .map(|f| {
                f.components
                    .iter()
                    .map(|c| MixtureComponent {
                        weight: c.weight,
                        mean: c.mean.position(),
                        sigma: c.sigma_translation_m,
                    })
                    .collect()
            })
            .collect())
    }
}
