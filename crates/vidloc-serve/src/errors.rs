//! Every error the service answers is one line of JSON, `{"error": "..."}`, whatever produced
//! it: the handlers ([`ApiError`]) and the router's own answers (rewritten by the middleware in
//! [`crate::middleware`]).

use std::sync::atomic::Ordering;

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};

use crate::metrics::Metrics;
use crate::sessions::JobError;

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
