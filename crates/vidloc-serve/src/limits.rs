//! Bounded memory for request data. The work queue bounds *requests*, but 150 clients sending
//! 8 MiB each held 4.85 GB before any reached the queue; here every byte a request holds — its
//! body, then its decoded frame — is first reserved from one byte budget
//! ([`MemoryBudget`], a semaphore counting KiB). A request that does not fit is refused with 503
//! before its body is read, and a body is refused from its declared `Content-Length` (413)
//! before any of it arrives. Bodies must arrive within the body timeout (408).

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::http::{HeaderMap, StatusCode, header};
use http_body_util::BodyExt;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::errors::ApiError;
use crate::metrics::Metrics;

/// The budget's unit, bytes.
const UNIT: usize = 1024;

/// Bytes that requests may hold together.
#[derive(Debug, Clone)]
pub(crate) struct MemoryBudget {
    permits: Arc<Semaphore>,
    units: usize,
    metrics: Arc<Metrics>,
}

/// Bytes reserved from the budget; returned when dropped.
#[derive(Debug)]
pub(crate) struct Reservation {
    _permit: OwnedSemaphorePermit,
    budget: MemoryBudget,
}

impl Drop for Reservation {
    fn drop(&mut self) {
        // The permit goes back after this body; report the level it leaves.
        self.budget.report(self._permit.num_permits());
    }
}

impl MemoryBudget {
    pub(crate) fn new(bytes: usize, metrics: Arc<Metrics>) -> MemoryBudget {
        let units = (bytes / UNIT).clamp(1, Semaphore::MAX_PERMITS);
        metrics
            .memory_budget_bytes
            .store((units * UNIT) as u64, Ordering::Relaxed);
        MemoryBudget {
            permits: Arc::new(Semaphore::new(units)),
            units,
            metrics,
        }
    }

    /// Reserves `bytes` now, or refuses with 503 (the budget is not waited for: a waiting
    /// request would hold its connection, and the client is better told to retry); 413 when
    /// `bytes` is more than the whole budget, which no retry can change.
    pub(crate) fn reserve(&self, bytes: usize, what: &str) -> Result<Reservation, ApiError> {
        let units = bytes.div_ceil(UNIT).max(1);
        if units > self.units {
            return Err(ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                format!(
                    "{what} needs {bytes} bytes, more than the whole memory budget of {} bytes \
                     (--memory-budget)",
                    self.units * UNIT
                ),
            ));
        }
        let permit = u32::try_from(units)
            .ok()
            .and_then(|u| self.permits.clone().try_acquire_many_owned(u).ok())
            .ok_or_else(|| {
                self.metrics.budget_refusals.fetch_add(1, Ordering::Relaxed);
                ApiError::busy(format!(
                    "the memory budget for requests in flight is spent ({what} needs {bytes} bytes); \
                     retry shortly"
                ))
            })?;
        self.report(0);
        Ok(Reservation {
            _permit: permit,
            budget: self.clone(),
        })
    }

    /// Publishes the bytes in use (`returning` units are about to go back).
    fn report(&self, returning: usize) {
        let used = self.units - self.permits.available_permits() - returning;
        let bytes = (used * UNIT) as u64;
        self.metrics.memory_in_use_bytes.store(bytes, Ordering::Relaxed);
        self.metrics.memory_peak_bytes.fetch_max(bytes, Ordering::Relaxed);
    }
}

/// Reads a request body of at most `max_bytes`, holding its bytes in `budget`, within `timeout`.
///
/// A declared `Content-Length` over the limit is refused at once (413, the body unread); a body
/// without one (chunked) reserves the whole limit. The connection is closed after a refused or
/// timed-out body, whose rest is never read.
pub(crate) async fn read_body(
    headers: &HeaderMap,
    body: Body,
    max_bytes: usize,
    budget: &MemoryBudget,
    timeout: Duration,
) -> Result<(Bytes, Reservation), ApiError> {
    let declared = match headers.get(header::CONTENT_LENGTH) {
        None => None,
        Some(v) => Some(
            v.to_str()
                .ok()
                .and_then(|s| s.trim().parse::<u64>().ok())
                .ok_or_else(|| ApiError::new(StatusCode::BAD_REQUEST, "bad Content-Length").closing())?,
        ),
    };
    if let Some(n) = declared.filter(|&n| n > max_bytes as u64) {
        return Err(too_large(max_bytes, &format!("declared {n} bytes")));
    }
    let expected = declared.map_or(max_bytes, |n| n as usize);
    let reservation = budget.reserve(expected, "the body").map_err(ApiError::closing)?;
    let collect = async {
        let mut body = body;
        let mut bytes = Vec::with_capacity(expected.min(max_bytes));
        while let Some(frame) = body.frame().await {
            let frame = frame.map_err(|e| {
                ApiError::new(StatusCode::BAD_REQUEST, format!("cannot read the body: {e}")).closing()
            })?;
            if let Ok(data) = frame.into_data() {
                if bytes.len() + data.len() > expected {
                    return Err(too_large(max_bytes, "more than declared or allowed"));
                }
                bytes.extend_from_slice(&data);
            }
        }
        Ok(Bytes::from(bytes))
    };
    let bytes = tokio::time::timeout(timeout, collect).await.map_err(|_| {
        ApiError::new(
            StatusCode::REQUEST_TIMEOUT,
            format!(
                "the body did not arrive within {} s (--body-timeout)",
                timeout.as_secs_f64()
            ),
        )
        .closing()
    })??;
    Ok((bytes, reservation))
}

fn too_large(max_bytes: usize, what: &str) -> ApiError {
    ApiError::new(
        StatusCode::PAYLOAD_TOO_LARGE,
        format!("body exceeds the size limit of {max_bytes} bytes ({what}; --max-body)"),
    )
    .closing()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_budget_refuses_what_does_not_fit_and_takes_back_what_is_returned() {
        let metrics = Arc::new(Metrics::default());
        let budget = MemoryBudget::new(10 * UNIT, metrics.clone());
        let level = || metrics.memory_in_use_bytes.load(Ordering::Relaxed);
        let a = budget.reserve(6 * UNIT, "a").unwrap();
        assert_eq!(level(), 6 * UNIT as u64);
        let refused = budget.reserve(5 * UNIT, "b").unwrap_err();
        assert_eq!(refused.status, StatusCode::SERVICE_UNAVAILABLE);
        let b = budget.reserve(4 * UNIT - 100, "c").unwrap();
        assert_eq!(level(), 10 * UNIT as u64, "rounded up to whole units");
        drop(a);
        assert_eq!(level(), 4 * UNIT as u64);
        drop(b);
        assert_eq!(level(), 0);
        assert_eq!(
            metrics.memory_peak_bytes.load(Ordering::Relaxed),
            10 * UNIT as u64
        );
        assert_eq!(metrics.budget_refusals.load(Ordering::Relaxed), 1);
        let whole = budget.reserve(11 * UNIT, "d").unwrap_err();
        assert_eq!(
            whole.status,
            StatusCode::PAYLOAD_TOO_LARGE,
            "more than the whole budget"
        );
    }
}
