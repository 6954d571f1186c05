//! The inference worker: one thread that owns the model and every session's [`Relocalizer`],
//! fed by a **bounded** queue. HTTP handlers never touch the network; they enqueue a job with
//! `try_send` (a full queue is the 503 of the service) and await the reply. One worker keeps
//! the CPU to one frame at a time (the backend parallelises inside each op) and needs neither
//! the model nor the relocalizers to be shareable between threads.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use tokio::sync::{mpsc, oneshot};
use vidloc_data::image::rgb_from_bytes;
use vidloc_nn::predict::{Estimate, InputFrame, PredictError, Relocalizer, StreamOptions, TrainedModel};

use crate::metrics::Metrics;

/// Opaque session id (32 hex digits).
pub type SessionId = String;

/// Why a job failed; each maps to one HTTP status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JobError {
    /// No such session (never created, deleted or expired): 404.
    UnknownSession(SessionId),
    /// The body is no decodable PNG/JPEG: 400.
    BadImage(String),
    /// A decodable image the model cannot use (size changed mid-session, too small): 422.
    Unusable(String),
    /// The session limit is reached: 503.
    TooManySessions(usize),
}

/// What a frame job returns.
#[derive(Debug, Clone)]
pub struct FrameReply {
    /// Index of the frame just received within its session.
    pub frame_index: usize,
    /// The estimate that became due (of frame `frame_index − lag`), if any.
    pub estimate: Option<Estimate>,
}

pub enum Job {
    Create {
        reply: oneshot::Sender<Result<SessionId, JobError>>,
    },
    Frame {
        session: SessionId,
        image: Vec<u8>,
        timestamp: Option<f64>,
        reply: oneshot::Sender<Result<FrameReply, JobError>>,
    },
    Delete {
        session: SessionId,
        reply: oneshot::Sender<Result<Vec<Estimate>, JobError>>,
    },
    /// Drop sessions idle for longer than the TTL.
    Expire,
}

struct Session {
    relocalizer: Relocalizer,
    last_used: Instant,
}

/// Settings of the worker.
#[derive(Debug, Clone, Copy)]
pub struct WorkerConfig {
    pub stream: StreamOptions,
    pub session_ttl: Duration,
    pub max_sessions: usize,
    pub queue_capacity: usize,
}

/// Starts the worker thread; `load` runs on it and builds the model. Returns the job queue, or
/// the loading error.
pub fn start(
    load: Box<dyn FnOnce() -> Result<TrainedModel, PredictError> + Send>,
    config: WorkerConfig,
    metrics: Arc<Metrics>,
) -> Result<mpsc::Sender<Job>, PredictError> {
    let (tx, mut rx) = mpsc::channel::<Job>(config.queue_capacity.max(1));
    let (ready_tx, ready_rx) = std::sync::mpsc::channel::<Result<(), PredictError>>();
    std::thread::Builder::new()
        .name("vidloc-serve-worker".into())
        .spawn(move || {
            let model = match load() {
                Ok(m) => {
                    let _ = ready_tx.send(Ok(()));
                    Arc::new(m)
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                    return;
                }
            };
            let mut sessions: HashMap<SessionId, Session> = HashMap::new();
            while let Some(job) = rx.blocking_recv() {
                handle(job, &model, &config, &mut sessions, &metrics);
            }
        })
        .map_err(|e| PredictError::Usage(format!("cannot start the worker thread: {e}")))?;
    match ready_rx.recv() {
        Ok(Ok(())) => Ok(tx),
        Ok(Err(e)) => Err(e),
        Err(_) => Err(PredictError::Usage(
            "the worker thread died while loading the model".into(),
        )),
    }
}

fn handle(
    job: Job,
    model: &Arc<TrainedModel>,
    config: &WorkerConfig,
    sessions: &mut HashMap<SessionId, Session>,
    metrics: &Metrics,
) {
    // The gauge is set before a reply goes out, so a client that saw its answer sees the count.
    let gauge = |sessions: &HashMap<SessionId, Session>| {
        metrics.sessions.store(sessions.len() as u64, Ordering::Relaxed);
    };
    match job {
        Job::Create { reply } => {
            let result = if sessions.len() >= config.max_sessions {
                Err(JobError::TooManySessions(config.max_sessions))
            } else {
                match Relocalizer::streaming(model.clone(), config.stream) {
                    Ok(relocalizer) => {
                        let id = format!("{:032x}", rand::random::<u128>());
                        sessions.insert(
                            id.clone(),
                            Session {
                                relocalizer,
                                last_used: Instant::now(),
                            },
                        );
                        Ok(id)
                    }
                    Err(e) => Err(JobError::Unusable(e.to_string())),
                }
            };
            gauge(sessions);
            let _ = reply.send(result);
        }
        Job::Frame {
            session,
            image,
            timestamp,
            reply,
        } => {
            let result = (|| {
                let s = sessions
                    .get_mut(&session)
                    .ok_or_else(|| JobError::UnknownSession(session.clone()))?;
                s.last_used = Instant::now();
                let rgb = rgb_from_bytes(&image).map_err(JobError::BadImage)?;
                // Frames of the training data's camera are undistorted as its frames were.
                let rgb = match model.lens() {
                    Some(lens) => lens.undistort_rgb_if_fits(rgb),
                    None => rgb,
                };
                let index = s.relocalizer.frames_pushed();
                let frame = InputFrame {
                    rgb: Some(rgb),
                    depth: None,
                    timestamp: timestamp.unwrap_or(index as f64 / 30.0),
                };
                let estimate = s
                    .relocalizer
                    .push(&frame)
                    .map_err(|e| JobError::Unusable(e.to_string()))?;
                Ok(FrameReply {
                    frame_index: index,
                    estimate,
                })
            })();
            let _ = reply.send(result);
        }
        Job::Delete { session, reply } => {
            let result = match sessions.remove(&session) {
                None => Err(JobError::UnknownSession(session)),
                Some(mut s) => s
                    .relocalizer
                    .finish()
                    .map_err(|e| JobError::Unusable(e.to_string())),
            };
            gauge(sessions);
            let _ = reply.send(result);
        }
        Job::Expire => {
            let ttl = config.session_ttl;
            sessions.retain(|_, s| s.last_used.elapsed() <= ttl);
            gauge(sessions);
        }
    }
}
