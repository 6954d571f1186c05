//! What the service localizes with — a trained network or a SCoRe Forest — as the worker
//! shares it between sessions ([`Shared`]), as one session runs it ([`SessionStream`]), and what
//! the handlers need to know of it ([`ModelInfo`]).

use std::sync::Arc;

use vidloc_data::lens::CameraLens;
use vidloc_forest::Forest;
use vidloc_nn::inference::{InputFrame, Relocalizer, StreamOptions, TrainedModel};
use vidloc_predict::{ForestPredictOptions, ForestStream, Outcome};

use crate::ServeError;

/// What the service localizes with. (Built once per service and moved onto the worker: the
/// variants' sizes do not matter.)
#[allow(clippy::large_enum_variant)]
pub enum ServedModel {
    /// A run written by `vidloc train` (colour, RGB-D or depth frames, as it was trained).
    Network(TrainedModel),
    /// A SCoRe Forest (RGB-D frames of its training camera), plain or with the temporal model
    /// (`options.temporal`, whose lag is the service's).
    Forest {
        forest: Forest,
        options: ForestPredictOptions,
    },
}

/// What the worker localizes with, shared by its sessions.
#[derive(Clone)]
pub(crate) enum Shared {
    Network(Arc<TrainedModel>),
    Forest(Arc<Forest>, Box<ForestPredictOptions>),
}

impl Shared {
    /// A new session's stream.
    pub(crate) fn stream(&self, options: StreamOptions) -> Result<SessionStream, String> {
        match self {
            Shared::Network(model) => Relocalizer::streaming(model.clone(), options)
                .map(|r| SessionStream::Network(Box::new(r)))
                .map_err(|e| e.to_string()),
            Shared::Forest(forest, forest_options) => ForestStream::new(forest.clone(), forest_options)
                .map(SessionStream::Forest)
                .map_err(|e| e.to_string()),
        }
    }
}

/// One session's localizer.
pub(crate) enum SessionStream {
    Network(Box<Relocalizer>),
    Forest(ForestStream),
}

impl SessionStream {
    /// The outcome that became due with `frame`, the session's frame `index`.
    pub(crate) fn push(&mut self, frame: InputFrame, index: usize) -> Result<Option<Outcome>, String> {
        match self {
            SessionStream::Network(r) => r
                .push(&frame)
                .map(|e| e.as_ref().map(Outcome::of))
                .map_err(|e| e.to_string()),
            SessionStream::Forest(f) => f
                .push(frame, &format!("frame {index}"))
                .map_err(|e| e.to_string()),
        }
    }

    /// The outcomes still due at the end of the stream.
    pub(crate) fn finish(&mut self) -> Result<Vec<Outcome>, String> {
        match self {
            SessionStream::Network(r) => r
                .finish()
                .map(|es| es.iter().map(Outcome::of).collect())
                .map_err(|e| e.to_string()),
            SessionStream::Forest(f) => f.finish().map_err(|e| e.to_string()),
        }
    }
}

/// What the handlers need to know of the loaded model.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// The smallest frame the model can use, width × height (smaller ones are refused): a
    /// network's input, a forest's training frames.
    pub input_size: (u32, u32),
    /// The window in use (VidLoc; the run's clip length unless configured); `None` for a forest.
    pub window: Option<usize>,
    /// The training camera's lens, where it is not a pinhole.
    pub lens: Option<CameraLens>,
    /// Whether frames need colour / depth.
    pub needs_color: bool,
    pub needs_depth: bool,
}

/// The facts of `model` with the stream options checked against it (a lag that does not fit
/// the window is an error here, before serving).
pub(crate) fn model_info(model: &Shared, stream: StreamOptions) -> Result<ModelInfo, ServeError> {
    match model {
        Shared::Network(model) => {
            let probe = Relocalizer::streaming(model.clone(), stream)?;
            let [width, height] = model.config().data.crop;
            let input = model.config().data.input;
            Ok(ModelInfo {
                input_size: (width, height),
                window: Some(probe.window()),
                lens: model.lens().copied(),
                needs_color: input.uses_color(),
                needs_depth: input.uses_depth(),
            })
        }
        Shared::Forest(forest, options) => {
            if stream.window.is_some() {
                return Err(ServeError::Config(
                    "--window applies to VidLoc runs, not to a forest".into(),
                ));
            }
            match (&options.temporal, stream.lag) {
                (None, lag) if lag > 0 => {
                    return Err(ServeError::Config(
                        "--lag applies to a forest only with --temporal".into(),
                    ));
                }
                (Some((temporal, _)), lag) if temporal.lag != Some(lag) => {
                    return Err(ServeError::Config(format!(
                        "the temporal model's lag {:?} is not the service's lag {lag}",
                        temporal.lag
                    )));
                }
                _ => {}
            }
            Ok(ModelInfo {
                input_size: forest.info.image_size.unwrap_or((1, 1)),
                window: None,
                lens: None,
                needs_color: true,
                needs_depth: true,
            })
        }
    }
}
