//! The live sessions, owned by the worker thread: one relocalizer (or forest stream) per camera
//! stream, the idle TTL and the rules a stream's frames follow (timestamps finite, ≥ 0 and
//! non-decreasing).
//!
//! An empty session costs a few hundred bytes: the relocalizer shares the model's LSTM stepper
//! and allocates its feature ring (window × `8H` floats) on the first frame — it used to copy
//! the recurrent weights per session (2.4 MB each, 621 MB at the default limit of 256). A
//! temporal forest session holds the hypotheses of its lag, bridged gap and maximum gap.

use std::collections::HashMap;
use std::time::{Duration, Instant};

use vidloc_nn::inference::StreamOptions;

use crate::model::{SessionStream, Shared};

/// Opaque session id (32 hex digits).
pub type SessionId = String;

/// Why a job failed; each maps to one HTTP status.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum JobError {
    /// No such session (never created, deleted or expired): 404.
    UnknownSession(SessionId),
    /// A timestamp that is not finite, negative, or before the session's last one: 400.
    BadTimestamp(String),
    /// A decodable image the model cannot use (size changed mid-session, no depth): 422.
    Unusable(String),
    /// The session limit is reached: 503.
    TooManySessions(usize),
}

/// One camera stream.
pub(crate) struct Session {
    pub(crate) stream: SessionStream,
    /// Frames accepted so far.
    frames: usize,
    last_used: Instant,
    /// Timestamp of the last frame, seconds.
    last_timestamp: Option<f64>,
}

impl Session {
    /// The timestamp of the next frame: `given` if finite, ≥ 0 and not before the last frame's;
    /// without one, frame index / 30 s (never before the last frame's).
    pub(crate) fn next_timestamp(&self, given: Option<f64>) -> Result<f64, JobError> {
        let last = self.last_timestamp.unwrap_or(0.0);
        match given {
            None => Ok((self.frames as f64 / 30.0).max(last)),
            Some(t) => {
                check_timestamp(t)?;
                if t < last {
                    return Err(JobError::BadTimestamp(format!(
                        "timestamp {t} is before the session's last frame ({last}): timestamps must not decrease"
                    )));
                }
                Ok(t)
            }
        }
    }

    /// Frames accepted so far (the next frame's index).
    pub(crate) fn frames_pushed(&self) -> usize {
        self.frames
    }

    /// Records a frame accepted at `timestamp`.
    pub(crate) fn accepted(&mut self, timestamp: f64) {
        self.frames += 1;
        self.last_timestamp = Some(timestamp);
    }
}

/// A timestamp is a finite, non-negative number of seconds.
pub(crate) fn check_timestamp(t: f64) -> Result<(), JobError> {
    if !t.is_finite() || t < 0.0 {
        return Err(JobError::BadTimestamp(format!(
            "timestamp {t} must be a finite number of seconds ≥ 0"
        )));
    }
    Ok(())
}

/// The sessions by id.
pub(crate) struct Sessions {
    by_id: HashMap<SessionId, Session>,
    model: Shared,
    stream: StreamOptions,
    ttl: Duration,
    max: usize,
}

impl Sessions {
    pub(crate) fn new(model: Shared, stream: StreamOptions, ttl: Duration, max: usize) -> Sessions {
        Sessions {
            by_id: HashMap::new(),
            model,
            stream,
            ttl,
            max,
        }
    }

    pub(crate) fn len(&self) -> usize {
        self.by_id.len()
    }

    /// Opens a session; its id is 32 random hex digits.
    pub(crate) fn create(&mut self) -> Result<SessionId, JobError> {
        if self.by_id.len() >= self.max {
            return Err(JobError::TooManySessions(self.max));
        }
        let stream = self.model.stream(self.stream).map_err(JobError::Unusable)?;
        let id = format!("{:032x}", rand::random::<u128>());
        self.by_id.insert(
            id.clone(),
            Session {
                stream,
                frames: 0,
                last_used: Instant::now(),
                last_timestamp: None,
            },
        );
        Ok(id)
    }

    /// The session, marked as used now.
    pub(crate) fn get(&mut self, id: &str) -> Result<&mut Session, JobError> {
        let s = self
            .by_id
            .get_mut(id)
            .ok_or_else(|| JobError::UnknownSession(id.to_string()))?;
        s.last_used = Instant::now();
        Ok(s)
    }

    pub(crate) fn remove(&mut self, id: &str) -> Result<Session, JobError> {
        self.by_id
            .remove(id)
            .ok_or_else(|| JobError::UnknownSession(id.to_string()))
    }

    /// Drops the sessions idle for longer than the TTL.
    pub(crate) fn expire(&mut self) {
        let ttl = self.ttl;
        self.by_id.retain(|_, s| s.last_used.elapsed() <= ttl);
    }
}
