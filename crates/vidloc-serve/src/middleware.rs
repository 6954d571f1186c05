//! Middleware that keeps every answer a one-line JSON error: the router's own answers (405 for a
//! known path with another method, which axum sends with an empty body: [`json_error_bodies`]
//! rewrites those), and over-long request targets or heads ([`head_limits`]: 414/431 answered
//! here, below hyper's own much higher ceilings, whose answers would have no body).

use std::sync::Arc;

use axum::body::HttpBody;
use axum::extract::{Request, State};
use axum::http::{StatusCode, header};
use axum::middleware::Next;
use axum::response::Response;

use crate::errors::{ApiError, count};
use crate::state::AppState;

/// Refuses a request target over `max_uri_bytes` (414) or a head over `max_header_bytes` (431).
pub(crate) async fn head_limits(
    State(state): State<Arc<AppState>>,
    request: Request,
    next: Next,
) -> Response {
    let limits = &state.limits;
    let target = request.uri().path_and_query().map_or(0, |p| p.as_str().len());
    let head: usize = request
        .headers()
        .iter()
        .map(|(k, v)| k.as_str().len() + v.len() + 4)
        .sum();
    let refusal = if target > limits.max_uri_bytes {
        Some(ApiError::new(
            StatusCode::URI_TOO_LONG,
            format!(
                "the request target is {target} bytes, over the limit of {}",
                limits.max_uri_bytes
            ),
        ))
    } else if head > limits.max_header_bytes {
        Some(ApiError::new(
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            format!(
                "the request headers are {head} bytes, over the limit of {}",
                limits.max_header_bytes
            ),
        ))
    } else {
        None
    };
    match refusal {
        Some(e) => count(&state.metrics, Err(e.closing())),
        None => next.run(request).await,
    }
}

/// Gives an error response without a body (the router's 405, for one) the JSON error body.
pub(crate) async fn json_error_bodies(
    State(state): State<Arc<AppState>>,
    request: Request,
    next: Next,
) -> Response {
    let response = next.run(request).await;
    let status = response.status();
    let empty = response.body().is_end_stream();
    if !(status.is_client_error() || status.is_server_error()) || !empty {
        return response;
    }
    let (parts, _) = response.into_parts();
    let reason = status.canonical_reason().unwrap_or("error").to_lowercase();
    let message = if status == StatusCode::METHOD_NOT_ALLOWED {
        let allowed = parts
            .headers
            .get(header::ALLOW)
            .and_then(|v| v.to_str().ok())
            .unwrap_or("");
        format!("{reason}: this route answers {allowed}")
    } else {
        reason
    };
    let mut fixed = count(&state.metrics, Err(ApiError::new(status, message)));
    for (name, value) in &parts.headers {
        if name != header::CONTENT_TYPE && name != header::CONTENT_LENGTH {
            fixed.headers_mut().insert(name.clone(), value.clone());
        }
    }
    fixed
}
