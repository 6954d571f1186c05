//! `vidloc serve`: a relocalization service over HTTP — a client sends camera frames, the
//! server answers with poses — on axum/tokio.
//!
//! ```text
//! POST   /v1/sessions                       → 201 {"session": ID, "lag": L, "window": T}
//! POST   /v1/sessions/{id}/frames[?timestamp=S&depth_scale=U]
//!                                           body: one PNG or JPEG image, or multipart/form-data
//!                                           with the parts color and depth (16-bit PNG)
//!                                           → 200 {"session", "frame_index", "estimate", "latency_ms"}
//! DELETE /v1/sessions/{id}                  → 200 {"session", "estimates": [the last L frames]}
//! GET    /healthz                           → 200 {"status": "ok"}
//! GET    /metrics                           → Prometheus text (frames, errors, rejections,
//!                                             latency histogram, live sessions, memory budget)
//! ```
//!
//! Each session is one camera stream with its own [`vidloc_nn::inference::Relocalizer`] (feature
//! ring buffer and window; `estimate` is the pose of frame `frame_index − lag`, `null` during a
//! session's first `lag` frames; see [`vidloc_nn::inference::stream`]), or, serving a SCoRe
//! Forest ([`ServedModel::Forest`]), its own [`vidloc_predict::ForestStream`] (plain, or the
//! temporal model with the service's lag). Sessions idle for longer than the TTL are dropped.
//!
//! Errors are one-line JSON `{"error": "..."}` for every status ([`errors`]), and the server
//! keeps serving: 400 empty body, undecodable image (truncated JPEG, text, other formats), a bad
//! timestamp (not finite, negative, before the session's last one); 401 missing or wrong bearer
//! token (`WWW-Authenticate: Bearer`); 404 unknown (or expired) session and unknown route (long
//! ids are not echoed whole); 405 another method; 408 a body slower than the body timeout; 413
//! a body over the size limit (from `Content-Length`, before reading) or an image over the
//! pixel limit (from its header, before decoding); 414/431 an over-long target or head; 415
//! another `Content-Type` than PNG, JPEG or octet-stream; 422 an image the model cannot use
//! (smaller than the model's input, other size than the session's first frame, no depth for an
//! RGB-D run). 503 with `Retry-After` when the bounded work queue is full, the session limit is
//! reached or the memory budget of request data is spent — memory never grows with the load.
//!
//! Safe defaults: loopback address; a non-loopback `listen` needs a bearer token
//! ([`ServeConfig::token`], compared in constant time); limits and timeouts ([`Limits`],
//! [`Timeouts`]) on everything a client controls; graceful shutdown with a deadline
//! ([`Service::run`]'s `shutdown` future; the CLI wires SIGINT/SIGTERM). All inference runs on
//! one worker thread ([`worker`]); decoding on a bounded pool beside it ([`decode`]).
//!
//! Modules: [`config`] settings and their checks, [`limits`] the memory budget and body
//! reading, [`decode`] the decoding pool, [`model`] what is served (network or forest) and a
//! session's localizer, [`sessions`] the streams, [`worker`] inference,
//! [`routes`] the API (its shared [`state`]), [`server`] connections and timeouts, [`errors`] and
//! [`middleware`] the JSON errors.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod auth;
mod blocking;
pub mod config;
mod decode;
mod errors;
mod limits;
mod metrics;
mod middleware;
mod model;
mod routes;
mod server;
mod sessions;
mod state;
mod worker;

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use tokio::net::TcpListener;
use tokio::sync::mpsc;
use vidloc_nn::inference::InferenceError;

pub use auth::tokens_equal;
pub use config::{Limits, ServeConfig, Timeouts};
pub use metrics::{LATENCY_BUCKETS_S, Metrics};
use model::ModelInfo;
pub use model::ServedModel;
use worker::{Job, WorkerConfig};

/// Why the service could not run.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(transparent)]
    Model(#[from] InferenceError),
    #[error(transparent)]
    Forest(#[from] vidloc_forest::ForestError),
    #[error("{0}")]
    Config(String),
    #[error("listening on {addr}: {error}")]
    Io { addr: SocketAddr, error: std::io::Error },
    #[error("starting the async runtime: {0}")]
    Runtime(std::io::Error),
}

/// A service with its model loaded and its settings checked, not yet listening.
pub struct Service {
    config: ServeConfig,
    jobs: mpsc::Sender<Job>,
    info: ModelInfo,
    metrics: Arc<Metrics>,
}

impl Service {
    /// Checks `config`, loads the model on the worker thread (`load` runs there: the model never
    /// crosses threads) and checks the stream options against it. Blocks while loading; every
    /// configuration error surfaces here, before a port is opened.
    pub fn start(
        config: ServeConfig,
        load: Box<dyn FnOnce() -> Result<ServedModel, ServeError> + Send>,
    ) -> Result<Service, ServeError> {
        config.validate()?;
        let metrics = Arc::new(Metrics::default());
        let (jobs, info) = worker::start(
            load,
            WorkerConfig {
                stream: config.stream,
                session_ttl: config.session_ttl,
                max_sessions: config.max_sessions,
                queue_capacity: config.queue_capacity,
            },
            metrics.clone(),
        )?;
        Ok(Service {
            config,
            jobs,
            info,
            metrics,
        })
    }

    /// The window every session uses (VidLoc runs; `None` for a forest).
    pub fn window(&self) -> Option<usize> {
        self.info.window
    }

    /// Serves on `listener` until `shutdown` completes, then lets the requests in flight finish
    /// for up to [`Timeouts::shutdown`] and closes what is left.
    pub async fn run(
        self,
        listener: TcpListener,
        shutdown: impl Future<Output = ()> + Send + 'static,
    ) -> Result<(), ServeError> {
        let config = self.config;
        let addr = listener.local_addr().map_err(|error| ServeError::Io {
            addr: config.listen,
            error,
        })?;
        if !addr.ip().is_loopback() && config.token.is_none() {
            return Err(ServeError::Config(format!(
                "{addr} is not a loopback address and no token is set"
            )));
        }
        let expiry = {
            let jobs = self.jobs.clone();
            let period = (config.session_ttl / 4).clamp(Duration::from_millis(50), Duration::from_secs(10));
            tokio::spawn(async move {
                let mut tick = tokio::time::interval(period);
                loop {
                    tick.tick().await;
                    // A full queue skips a round; the next tick tries again.
                    let _ = jobs.try_send(Job::Expire);
                }
            })
        };
        let limits = config.limits;
        let state = Arc::new(state::AppState {
            jobs: self.jobs,
            metrics: self.metrics.clone(),
            token: config.token.clone(),
            lag: config.stream.lag,
            window: config.stream.window,
            max_body_bytes: config.max_body_bytes,
            limits,
            timeouts: config.timeouts,
            budget: limits::MemoryBudget::new(limits.memory_budget_bytes, self.metrics.clone()),
            decoder: decode::Decoder::new(limits.decode_threads, limits.max_pixels, &self.info),
        });
        server::run(
            listener,
            routes::router(state),
            config.timeouts,
            self.metrics,
            shutdown,
        )
        .await;
        expiry.abort();
        Ok(())
    }
}

/// [`Service::start`] then [`Service::run`] (from within a multi-threaded runtime).
pub async fn serve(
    listener: TcpListener,
    config: ServeConfig,
    load: Box<dyn FnOnce() -> Result<ServedModel, ServeError> + Send>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), ServeError> {
    let service = tokio::task::block_in_place(|| Service::start(config, load))?;
    service.run(listener, shutdown).await
}
