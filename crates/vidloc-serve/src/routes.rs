//! The HTTP API: the handlers, their JSON, and the router with its middleware (head limits,
//! token, JSON error bodies). A frame request goes: media type and timestamp checked, body read
//! within the memory budget ([`crate::limits`]), decoded on the pool ([`crate::decode`]),
//! pushed by the worker ([`crate::worker`]).

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Instant;

use axum::Router;
use axum::extract::rejection::QueryRejection;
use axum::extract::{DefaultBodyLimit, Path, Query, Request, State};
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post};
use serde::{Deserialize, Serialize};
use tokio::sync::{mpsc, oneshot};
use vidloc_predict::{Outcome, PoseRecord, UncertaintyRecord};

use crate::auth;
use crate::decode::{check_media_type, frame_parts};
use crate::errors::{ApiError, count, echo};
use crate::limits::read_body;
use crate::middleware::{head_limits, json_error_bodies};
use crate::sessions::JobError;
use crate::sessions::check_timestamp;
use crate::state::AppState;
use crate::worker::Job;

/// Sends a job to the worker and waits for its answer; a full queue is a 503.
async fn run_job<T>(
    state: &AppState,
    make: impl FnOnce(oneshot::Sender<Result<T, JobError>>) -> Job,
) -> Result<T, ApiError> {
    let (tx, rx) = oneshot::channel();
    state.jobs.try_send(make(tx)).map_err(|e| match e {
        mpsc::error::TrySendError::Full(_) => ApiError::busy("the work queue is full; retry shortly"),
        mpsc::error::TrySendError::Closed(_) => ApiError::busy("shutting down"),
    })?;
    let result = rx.await.map_err(|_| ApiError::busy("the worker stopped"))?;
    Ok(result?)
}

#[derive(Serialize)]
struct EstimateJson {
    /// The frame the pose is of (within the session).
    frame: usize,
    timestamp: f64,
    /// `null` when the model has no estimate for the frame (a forest frame RANSAC found no pose
    /// for; `uncertainty` says why): a failure, as in every metric.
    pose: Option<PoseRecord>,
    uncertainty: UncertaintyRecord,
}

impl From<&Outcome> for EstimateJson {
    fn from(e: &Outcome) -> EstimateJson {
        EstimateJson {
            frame: e.frame,
            timestamp: e.timestamp,
            pose: e.estimate.as_ref().map(PoseRecord::from),
            uncertainty: e.uncertainty.clone(),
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
    /// Units per metre of the depth part's samples (default 1000: millimetres; TUM: 5000).
    depth_scale: Option<f64>,
}

/// Depth PNG units per metre when a frame does not say.
const DEFAULT_DEPTH_SCALE: f64 = 1000.0;

fn json<T: Serialize>(status: StatusCode, value: &T) -> Response {
    match serde_json::to_string(value) {
        Ok(body) => (status, [(header::CONTENT_TYPE, "application/json")], body).into_response(),
        Err(e) => ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            format!("cannot write the answer: {e}"),
        )
        .into_response(),
    }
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
    count(&state.metrics, result)
}

async fn post_frame(
    State(state): State<Arc<AppState>>,
    Path(session): Path<String>,
    query: Result<Query<FrameQuery>, QueryRejection>,
    request: Request,
) -> Response {
    let start = Instant::now();
    let result = async {
        let Query(query) =
            query.map_err(|e| ApiError::new(StatusCode::BAD_REQUEST, format!("bad query: {e}")))?;
        if let Some(t) = query.timestamp {
            check_timestamp(t)?;
        }
        let depth_scale = query.depth_scale.unwrap_or(DEFAULT_DEPTH_SCALE);
        if !(depth_scale.is_finite() && depth_scale > 0.0) {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                format!("depth_scale {depth_scale} must be a positive number of units per metre"),
            ));
        }
        let (head, body) = request.into_parts();
        let headers = &head.headers;
        check_media_type(headers)?;
        let (bytes, body_reservation) = read_body(
            headers,
            body,
            state.max_body_bytes,
            &state.budget,
            state.timeouts.body,
        )
        .await?;
        if bytes.is_empty() {
            return Err(ApiError::new(
                StatusCode::BAD_REQUEST,
                "empty body: expected a PNG or JPEG image",
            ));
        }
        let parts = frame_parts(head, bytes).await?;
        let frame = state.decoder.decode(parts, depth_scale, &state.budget).await?;
        drop(body_reservation);
        let reply = run_job(&state, |reply| Job::Frame {
            session: session.clone(),
            frame,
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
    count(&state.metrics, result)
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
    count(&state.metrics, result)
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

async fn not_found(State(state): State<Arc<AppState>>, uri: axum::http::Uri) -> Response {
    count(
        &state.metrics,
        Err(ApiError::new(
            StatusCode::NOT_FOUND,
            format!("no such route: {}", echo(uri.path())),
        )),
    )
}

/// The application: routes, token check, head limits, JSON error bodies.
pub(crate) fn router(state: Arc<AppState>) -> Router {
    let protected = Router::new()
        .route("/v1/sessions", post(create_session))
        // The body is read within `--max-body` and the memory budget by the handler; a
        // multipart body is parsed from those bytes, so axum's own limit does not apply again.
        .route(
            "/v1/sessions/{id}/frames",
            post(post_frame).layer(DefaultBodyLimit::disable()),
        )
        .route("/v1/sessions/{id}", delete(delete_session))
        .route("/metrics", get(metrics_text))
        .fallback(not_found)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            auth::require_token,
        ));
    Router::new()
        .route("/healthz", get(healthz))
        .merge(protected)
        .layer(axum::middleware::from_fn_with_state(
            state.clone(),
            json_error_bodies,
        ))
        .layer(axum::middleware::from_fn_with_state(state.clone(), head_limits))
        .with_state(state)
}
