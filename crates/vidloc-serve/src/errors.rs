//! Every error the service answers is one line of JSON, `{"error": "..."}`, whatever produced
//! it: the handlers ([`ApiError`]), the router's own answers (405 for a known path with another
//! method, which axum sends with an empty body: [`json_error_bodies`] rewrites those), and
//! over-long request targets or heads ([`head_limits`]: 414/431 answered here, below hyper's
//! own much higher ceilings, whose answers would have no body).

use std::sync::Arc;
use std::sync::atomic::Ordering;

use axum::body::HttpBody;
use axum::extract::{Request, State};
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::metrics::Metrics;
use crate::routes::AppState;
use crate::worker::JobError;

/// Characters of a client-supplied value (a session id) that an error message repeats.
const ECHOED_CHARS: usize = 40;

/// A one-line JSON error with its status.
#[derive(Debug)]
pub(crate) struct ApiError {
    pub(crate) status: StatusCode,
    message: String,
    /// Close the connection after answering (the request body was not read to its end).
    close: bool,
}

impl ApiError {
    pub(crate) fn new(status: StatusCode, message: impl Into<String>) -> ApiError {
        ApiError {
            status,
            message: message.into(),
            close: false,
        }
    }

    /// The same error, answered with `Connection: close`.
    pub(crate) fn closing(mut self) -> ApiError {
        self.close = true;
        self
    }

    pub(crate) fn busy(message: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::SERVICE_UNAVAILABLE, message)
    }
}

/// A client-supplied value as an error message repeats it: at most [`ECHOED_CHARS`] characters.
pub(crate) fn echo(value: &str) -> String {
    match value.char_indices().nth(ECHOED_CHARS) {
        None => value.to_string(),
        Some((end, _)) => format!("{}… ({} bytes)", &value[..end], value.len()),
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = serde_json::json!({ "error": self.message }).to_string();
        let mut response = (self.status, [(header::CONTENT_TYPE, "application/json")], body).into_response();
        let headers = response.headers_mut();
        if self.status == StatusCode::SERVICE_UNAVAILABLE {
            headers.insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
        }
        if self.status == StatusCode::UNAUTHORIZED {
            headers.insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        if self.close {
            headers.insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
        response
    }
}

impl From<JobError> for ApiError {
    fn from(e: JobError) -> ApiError {
        match e {
            JobError::UnknownSession(id) => {
                ApiError::new(StatusCode::NOT_FOUND, format!("unknown session {}", echo(&id)))
            }
            JobError::BadTimestamp(why) => ApiError::new(StatusCode::BAD_REQUEST, why),
            JobError::Unusable(why) => ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, why),
            JobError::TooManySessions(n) => ApiError::busy(format!("{n} sessions are open, the limit")),
        }
    }
}

/// Counts an error into the metrics (503 as a rejection, anything else as a client error) and
/// answers it.
pub(crate) fn count(metrics: &Metrics, result: Result<Response, ApiError>) -> Response {
    match result {
        Ok(r) => r,
        Err(e) => {
            let counter = if e.status == StatusCode::SERVICE_UNAVAILABLE {
                &metrics.rejected
            } else {
                &metrics.client_errors
            };
            counter.fetch_add(1, Ordering::Relaxed);
            e.into_response()
        }
    }
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_echoed_truncated() {
        assert_eq!(echo("abc"), "abc");
        let long = "é".repeat(5000);
        let e = echo(&long);
        assert!(e.starts_with(&"é".repeat(ECHOED_CHARS)), "{e}");
        assert!(e.ends_with("… (10000 bytes)"), "{e}");
        assert!(e.len() < 120);
    }
}
