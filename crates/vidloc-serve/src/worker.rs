//! The inference worker: one thread that owns the model and every session ([`Sessions`]), fed
//! by a **bounded** queue. HTTP handlers never touch the model; they decode the frame on the
//! decoding pool ([`crate::decode`]), enqueue a job with `try_send` (a full queue is the 503 of
//! the service) and await the reply. One worker keeps the CPU to one frame at a time (the
//! backend parallelises inside each op) and needs neither the model nor the relocalizers to be
//! shareable between threads; only decoded frames reach it, so no image can hold it for long.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use tokio::sync::{mpsc, oneshot};
use vidloc_data::lens::CameraLens;
use vidloc_forest::Forest;
use vidloc_nn::inference::{InputFrame, Relocalizer, StreamOptions, TrainedModel};
use vidloc_predict::{ForestPredictOptions, ForestStream, Outcome};

use crate::ServeError;
use crate::decode::Decoded;
use crate::metrics::Metrics;
use crate::sessions::{JobError, SessionId, Sessions};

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
    /// The outcome that became due with `frame`.
    pub(crate) fn push(&mut self, frame: &InputFrame, index: usize) -> Result<Option<Outcome>, String> {
        match self {
            SessionStream::Network(r) => r
                .push(frame)
                .map(|e| e.as_ref().map(Outcome::of))
                .map_err(|e| e.to_string()),
            SessionStream::Forest(f) => f
                .push(frame.clone(), &format!("frame {index}"))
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

/// What a frame job returns.
#[derive(Debug, Clone)]
pub struct FrameReply {
    /// Index of the frame just received within its session.
    pub frame_index: usize,
    /// The outcome that became due (of frame `frame_index − lag`), if any.
    pub estimate: Option<Outcome>,
}

pub enum Job {
    Create {
        reply: oneshot::Sender<Result<SessionId, JobError>>,
    },
    Frame {
        session: SessionId,
        /// The decoded frame, with its memory reservation (returned once it is pushed).
        frame: Decoded,
        timestamp: Option<f64>,
        reply: oneshot::Sender<Result<FrameReply, JobError>>,
    },
    Delete {
        session: SessionId,
        reply: oneshot::Sender<Result<Vec<Outcome>, JobError>>,
    },
    /// Drop sessions idle for longer than the TTL.
    Expire,
}

/// Settings of the worker.
#[derive(Debug, Clone, Copy)]
pub struct WorkerConfig {
    pub stream: StreamOptions,
    pub session_ttl: Duration,
    pub max_sessions: usize,
    pub queue_capacity: usize,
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
fn model_info(model: &Shared, stream: StreamOptions) -> Result<ModelInfo, ServeError> {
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

/// Starts the worker thread; `load` runs on it and builds the model, and the stream options are
/// checked against it. Returns the job queue and the model's facts, or the error.
pub fn start(
    load: Box<dyn FnOnce() -> Result<ServedModel, ServeError> + Send>,
    config: WorkerConfig,
    metrics: Arc<Metrics>,
) -> Result<(mpsc::Sender<Job>, ModelInfo), ServeError> {
    let (tx, mut rx) = mpsc::channel::<Job>(config.queue_capacity.max(1));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<ModelInfo, ServeError>>();
    std::thread::Builder::new()
        .name("vidloc-serve-worker".into())
        .spawn(move || {
            let loaded = load().and_then(|model| {
                let model = match model {
                    ServedModel::Network(m) => Shared::Network(Arc::new(m)),
                    ServedModel::Forest { forest, options } => {
                        Shared::Forest(Arc::new(forest), Box::new(options))
                    }
                };
                let info = model_info(&model, config.stream)?;
                Ok((model, info))
            });
            let model = match loaded {
                Ok((model, info)) => {
                    let _ = ready_tx.send(Ok(info));
                    model
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return;
                }
            };
            let mut sessions = Sessions::new(model, config.stream, config.session_ttl, config.max_sessions);
            while let Some(job) = rx.blocking_recv() {
                handle(job, &mut sessions, &metrics);
            }
        })
        .map_err(|e| ServeError::Config(format!("cannot start the worker thread: {e}")))?;
    match ready_rx.recv() {
        Ok(Ok(info)) => Ok((tx, info)),
        Ok(Err(e)) => Err(e),
        Err(_) => Err(ServeError::Config(
            "the worker thread died while loading the model".into(),
        )),
    }
}

fn handle(job: Job, sessions: &mut Sessions, metrics: &Metrics) {
    // The gauge is set before a reply goes out, so a client that saw its answer sees the count.
    let gauge = |sessions: &Sessions| {
        metrics.sessions.store(sessions.len() as u64, Ordering::Relaxed);
    };
    match job {
        Job::Create { reply } => {
            let result = sessions.create();
            gauge(sessions);
            let _ = reply.send(result);
        }
        Job::Frame {
            session,
            frame:
                Decoded {
                    rgb,
                    depth,
                    _reservation,
                },
            timestamp,
            reply,
        } => {
            let result = (|| {
                let s = sessions.get(&session)?;
                let timestamp = s.next_timestamp(timestamp)?;
                let index = s.frames_pushed();
                let frame = InputFrame {
                    rgb,
                    depth,
                    timestamp,
                };
                let estimate = s.stream.push(&frame, index).map_err(JobError::Unusable)?;
                s.accepted(timestamp);
                Ok(FrameReply {
                    frame_index: index,
                    estimate,
                })
            })();
            let _ = reply.send(result);
        }
        Job::Delete { session, reply } => {
            let result = sessions
                .remove(&session)
                .and_then(|mut s| s.stream.finish().map_err(JobError::Unusable));
            gauge(sessions);
            let _ = reply.send(result);
        }
        Job::Expire => {
            sessions.expire();
            gauge(sessions);
        }
    }
}
