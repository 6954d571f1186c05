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
use vidloc_nn::inference::{InputFrame, StreamOptions};
use vidloc_predict::Outcome;

use crate::ServeError;
use crate::decode::Decoded;
use crate::metrics::Metrics;
use crate::model::{ModelInfo, ServedModel, Shared, model_info};
use crate::sessions::{JobError, SessionId, Sessions};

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
                let estimate = s.stream.push(frame, index).map_err(JobError::Unusable)?;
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
