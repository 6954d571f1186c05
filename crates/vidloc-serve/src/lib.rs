//! `vidloc serve`: a relocalization service over HTTP — a client sends camera frames, the
//! server answers with poses — on axum/tokio.
//!
//! ```text
//! POST   /v1/sessions                       → 201 {"session": ID, "lag": L, "window": T}
//! POST   /v1/sessions/{id}/frames[?timestamp=S]   body: one PNG or JPEG image
//!                                           → 200 {"session", "frame_index", "estimate", "latency_ms"}
//! DELETE /v1/sessions/{id}                  → 200 {"session", "estimates": [the last L frames]}
//! GET    /healthz                           → 200 {"status": "ok"}
//! GET    /metrics                           → Prometheus text (frames, errors, rejections,
//!                                             latency histogram, live sessions)
//! ```
//!
//! Each session is one camera stream with its own [`vidloc_nn::predict::Relocalizer`] (feature
//! ring buffer and window; `estimate` is the pose of frame `frame_index − lag`, `null` during a
//! session's first `lag` frames; see [`vidloc_nn::predict::stream`]). Sessions idle for longer
//! than the TTL are dropped.
//!
//! Errors are one-line JSON `{"error": "..."}` with a 4xx status, and the server keeps serving:
//! 400 empty body, undecodable image (truncated JPEG, text, other formats) or a bad timestamp;
//! 401 missing or wrong bearer token (`WWW-Authenticate: Bearer`); 404 unknown (or expired)
//! session and unknown route; 413 body over the size limit; 422 an image the model cannot use
//! (other size than the session's first frame, smaller than the model's input, no depth for an
//! RGB-D run). 503 with `Retry-After` when the bounded work queue is full or the session limit
//! is reached — memory never grows with the load.
//!
//! Safe defaults: loopback address; a non-loopback `listen` needs a bearer token
//! ([`ServeConfig::token`], compared in constant time); body size limit; graceful shutdown that
//! answers the requests in flight ([`serve`]'s `shutdown` future; the CLI wires SIGINT/SIGTERM).
//! All inference runs on one worker thread ([`worker`]).

mod auth;
mod metrics;
pub mod worker;

use std::future::Future;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use axum::Router;
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{DefaultBodyLimit, Path, Query, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post};
use serde::{Deserialize, Serialize};
use tokio::sync::{mpsc, oneshot};
use vidloc_nn::predict::{Estimate, PredictError, StreamOptions, TrainedModel};
use vidloc_predict::{PoseRecord, UncertaintyRecord};

pub use auth::tokens_equal;
pub use metrics::{LATENCY_BUCKETS_S, Metrics};
use worker::{Job, JobError, WorkerConfig};

/// How the service runs.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeConfig {
    /// Address to listen on (default `127.0.0.1:7878`).
    pub listen: SocketAddr,
    /// Bearer token every request but `/healthz` must carry; required for non-loopback
    /// addresses.
    pub token: Option<String>,
    /// Sessions idle for longer are dropped.
    pub session_ttl: Duration,
    /// Largest accepted request body, bytes.
    pub max_body_bytes: usize,
    /// Jobs waiting for the worker before requests are refused with 503.
    pub queue_capacity: usize,
    /// Live sessions before `POST /v1/sessions` is refused with 503.
    pub max_sessions: usize,
    /// Lag and window of every session's relocalizer (MC dropout is not served).
    pub stream: StreamOptions,
}

impl Default for ServeConfig {
    fn default() -> Self {
        ServeConfig {
            listen: SocketAddr::from(([127, 0, 0, 1], 7878)),
            token: None,
            session_ttl: Duration::from_secs(300),
            max_body_bytes: 8 << 20,
            queue_capacity: 64,
            max_sessions: 256,
            stream: StreamOptions::default(),
        }
    }
}

/// Why the service could not run.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error(transparent)]
    Model(#[from] PredictError),
    #[error("{0}")]
    Config(String),
    #[error("listening on {addr}: {error}")]
    Io { addr: SocketAddr, error: std::io::Error },
}

impl ServeConfig {
    /// Refuses an unsafe configuration: a non-loopback address without a token, an empty
    /// token, zero limits.
    pub fn validate(&self) -> Result<(), ServeError> {
        if self.token.as_deref().is_some_and(|t| t.trim().is_empty()) {
            return Err(ServeError::Config("the bearer token is empty".into()));
        }
        if !self.listen.ip().is_loopback() && self.token.is_none() {
            return Err(ServeError::Config(format!(
                "{} is not a loopback address: give a bearer token (--token-file) so that only \
                 clients holding it are served",
                self.listen
            )));
        }
        if self.max_body_bytes == 0 || self.queue_capacity == 0 || self.max_sessions == 0 {
            return Err(ServeError::Config(
                "body limit, queue capacity and session limit must be positive".into(),
            ));
        }
        Ok(())
    }
}

/// Shared by the handlers.
struct AppState {
    jobs: mpsc::Sender<Job>,
    metrics: Arc<Metrics>,
    token: Option<String>,
    lag: usize,
    window: Option<usize>,
}

/// A one-line JSON error with its status.
#[derive(Debug)]
struct ApiError {
    status: StatusCode,
    message: String,
}

impl ApiError {
    fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            message: message.into(),
        }
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.message }).to_string();
        let mut response = (self.status, [(header::CONTENT_TYPE, "application/json")], body).into_response();
        if self.status == StatusCode::SERVICE_UNAVAILABLE {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
        }
        if self.status == StatusCode::UNAUTHORIZED {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

impl From<JobError> for ApiError {
    fn from(e: JobError) -> ApiError {
        match e {
            JobError::UnknownSession(id) => {
                ApiError::new(StatusCode::NOT_FOUND, format!("unknown session {id}"))
            }
            JobError::BadImage(why) => {
                ApiError::new(StatusCode::BAD_REQUEST, format!("undecodable image: {why}"))
            }
            JobError::Unusable(why) => ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, why),
            JobError::TooManySessions(n) => ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                format!("{n} sessions are open, the limit"),
            ),
        }
    }
}

/// Sends a job to the worker and waits for its answer; a full queue is a 503.
async fn run_job<T>(
    state: &AppState,
    make: impl FnOnce(oneshot::Sender<Result<T, JobError>>) -> Job,
) -> Result<T, ApiError> {
    let (tx, rx) = oneshot::channel();
    state.jobs.try_send(make(tx)).map_err(|e| match e {
        mpsc::error::TrySendError::Full(_) => ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "the work queue is full; retry shortly",
        ),
        mpsc::error::TrySendError::Closed(_) => {
            ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "shutting down")
        }
    })?;
    let result = rx
        .await
        .map_err(|_| ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "the worker stopped"))?;
    Ok(result?)
}

/// Counts an error response into the metrics.
fn count(state: &AppState, result: Result<Response, ApiError>) -> Response {
    match result {
        Ok(r) => r,
        Err(e) => {
            let counter = if e.status == StatusCode::SERVICE_UNAVAILABLE {
                &state.metrics.rejected
            } else {
                &state.metrics.client_errors
            };
            counter.fetch_add(1, Ordering::Relaxed);
            e.into_response()
        }
    }
}

#[derive(Serialize)]
struct EstimateJson {
    /// The frame the pose is of (within the session).
    frame: usize,
    timestamp: f64,
    pose: PoseRecord,
    uncertainty: UncertaintyRecord,
}

impl From<&Estimate> for EstimateJson {
    fn from(e: &Estimate) -> EstimateJson {
        EstimateJson {
            frame: e.frame,
            timestamp: e.timestamp,
            pose: PoseRecord::from(&e.pose),
            uncertainty: UncertaintyRecord::of(&e.uncertainty),
        }
    }
}

#[derive(Serialize)]
struct SessionCreated {
    session: String,
    lag: usize,
    window: Option<usize>,
}

#[derive(Serialize)]
struct FrameResponse {
    session: String,
    /// Index of the frame just received.
    frame_index: usize,
    /// The pose that became due (of frame `frame_index − lag`); `null` before.
    estimate: Option<EstimateJson>,
    /// Server-side time from receiving the request to answering it, milliseconds.
    latency_ms: f64,
}

#[derive(Serialize)]
struct SessionClosed {
    session: String,
    estimates: Vec<EstimateJson>,
}

#[derive(Deserialize)]
struct FrameQuery {
    timestamp: Option<f64>,
}

fn json<T: Serialize>(status: StatusCode, value: &T) -> Response {
    let body = serde_json::to_string(value).expect("responses serialise");
    (status, [(header::CONTENT_TYPE, "application/json")], body).into_response()
}

async fn create_session(State(state): State<Arc<AppState>>) -> Response {
    let result = run_job(&state, |reply| Job::Create { reply })
        .await
        .map(|session| {
            json(
                StatusCode::CREATED,
                &SessionCreated {
                    session,
                    lag: state.lag,
                    window: state.window,
                },
            )
        });
    count(&state, result)
}

async fn post_frame(
    State(state): State<Arc<AppState>>,
    Path(session): Path<String>,
    query: Result<Query<FrameQuery>, QueryRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Response {
    let start = Instant::now();
    let result = async {
        let Query(query) =
            query.map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, format!("bad query: {e}")))?;
        if let Some(t) = query.timestamp.filter(|t| !t.is_finite()) {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                format!("timestamp {t} is not finite"),
            ));
        }
        let body = body.map_err(|e| {
            let status = e.status();
            let message = if status == StatusCode::PAYLOAD_TOO_LARGE {
                "body exceeds the size limit".to_string()
            } else {
                format!("cannot read the body: {e}")
            };
            ApiError::new(status, message)
        })?;
        if body.is_empty() {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                "empty body: expected a PNG or JPEG image",
            ));
        }
        let reply = run_job(&state, |reply| Job::Frame {
            session: session.clone(),
            image: body.to_vec(),
            timestamp: query.timestamp,
            reply,
        })
        .await?;
        let latency = start.elapsed().as_secs_f64();
        state.metrics.frames.fetch_add(1, Ordering::Relaxed);
        state.metrics.observe_latency(latency);
        Ok(json(
            StatusCode::OK,
            &FrameResponse {
                session: session.clone(),
                frame_index: reply.frame_index,
                estimate: reply.estimate.as_ref().map(EstimateJson::from),
                latency_ms: latency * 1e3,
            },
        ))
    }
    .await;
    count(&state, result)
}

async fn delete_session(State(state): State<Arc<AppState>>, Path(session): Path<String>) -> Response {
    let result = run_job(&state, |reply| Job::Delete {
        session: session.clone(),
        reply,
    })
    .await
    .map(|estimates| {
        json(
            StatusCode::OK,
            &SessionClosed {
                session: session.clone(),
                estimates: estimates.iter().map(EstimateJson::from).collect(),
            },
        )
    });
    count(&state, result)
}

async fn healthz() -> Response {
    json(StatusCode::OK, &serde_json::json!({ "status": "ok" }))
}

async fn metrics_text(State(state): State<Arc<AppState>>) -> Response {
    (
        StatusCode::OK,
        [(header::CONTENT_TYPE, "text/plain; version=0.0.4")],
        state.metrics.render(),
    )
        .into_response()
}

async fn not_found(State(state): State<Arc<AppState>>) -> Response {
    count(&state, Err(ApiError::new(StatusCode::NOT_FOUND, "no such route")))
}

/// Serves on `listener` until `shutdown` completes, then answers the requests in flight and
/// returns. `load` builds the model on the worker thread (the model never crosses threads).
pub async fn serve(
    listener: tokio::net::TcpListener,
    config: ServeConfig,
    load: Box<dyn FnOnce() -> Result<TrainedModel, PredictError> + Send>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(), ServeError> {
    config.validate()?;
    let addr = listener.local_addr().map_err(|error| ServeError::Io {
        addr: config.listen,
        error,
    })?;
    if !addr.ip().is_loopback() && config.token.is_none() {
        return Err(ServeError::Config(format!(
            "{addr} is not a loopback address and no token is set"
        )));
    }
    let metrics = Arc::new(Metrics::default());
    let jobs = tokio::task::block_in_place(|| {
        worker::start(
            load,
            WorkerConfig {
                stream: config.stream,
                session_ttl: config.session_ttl,
                max_sessions: config.max_sessions,
                queue_capacity: config.queue_capacity,
            },
            metrics.clone(),
        )
    })?;
    let expiry = {
        let jobs = jobs.clone();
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
    let state = Arc::new(AppState {
        jobs,
        metrics,
        token: config.token.clone(),
        lag: config.stream.lag,
        window: config.stream.window,
    });
    let protected = Router::new()
        .route("/v1/sessions", post(create_session))
        .route("/v1/sessions/{id}/frames", post(post_frame))
        .route("/v1/sessions/{id}", delete(delete_session))
        .route("/metrics", get(metrics_text))
        .fallback(not_found)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ));
    let app = Router::new()
        .route("/healthz", get(healthz))
        .merge(protected)
        .layer(DefaultBodyLimit::max(config.max_body_bytes))
        .with_state(state);
    let result = axum::serve(listener, app)
        .with_graceful_shutdown(shutdown)
        .await
        .map_err(|error| ServeError::Io { addr, error });
    expiry.abort();
    result
}
