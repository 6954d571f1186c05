//! Bearer-token check for every route but `/healthz`, when the service has a token.

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{StatusCode, header};
use axum::middleware::Next;
use axum::response::Response;

use crate::errors::{ApiError, count};
use crate::state::AppState;

/// Whether two tokens are equal, in time that depends only on their lengths (no early exit on
/// the first differing byte, so response times do not reveal how much of a guess was right).
pub fn tokens_equal(a: &[u8], b: &[u8]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let diff = a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y));
    std::hint::black_box(diff) == 0
}

/// Passes requests with `Authorization: Bearer <token>`; 401 otherwise.
pub(crate) async fn require_token(
    State(state): State<Arc<AppState>>,
    request: Request,
    next: Next,
) -> Response {
    let Some(token) = &state.token else {
        return next.run(request).await;
    };
    let given = request
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "));
    match given {
        Some(g) if tokens_equal(g.trim().as_bytes(), token.as_bytes()) => next.run(request).await,
        Some(_) => count(
            &state.metrics,
            Err(ApiError::new(StatusCode::UNAUTHORIZED, "wrong bearer token")),
        ),
        None => count(
            &state.metrics,
            Err(ApiError::new(
                StatusCode::UNAUTHORIZED,
                "missing bearer token (Authorization: Bearer …)",
            )),
        ),
    }
}
