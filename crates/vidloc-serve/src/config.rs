//! The service's settings and their checks at start-up. Every limit and timeout lives here, with
//! its default, so that a bad value is refused before the port is opened instead of turning
//! every later request into an error (a window of 0 used to start fine and then answer 422 to
//! every session).

use std::net::SocketAddr;
use std::time::Duration;

use vidloc_nn::inference::StreamOptions;

use crate::ServeError;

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
    /// Largest accepted request body, bytes (refused from `Content-Length` before reading).
    pub max_body_bytes: usize,
    /// Jobs waiting for the worker before requests are refused with 503.
    pub queue_capacity: usize,
    /// Live sessions before `POST /v1/sessions` is refused with 503.
    pub max_sessions: usize,
    /// Lag and window of every session's relocalizer (MC dropout is not served).
    pub stream: StreamOptions,
    /// Memory and decoding limits.
    pub limits: Limits,
    /// Connection and shutdown timeouts.
    pub timeouts: Timeouts,
}

/// What one request, and all of them together, may hold in memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Bytes that request bodies and their decoded frames may hold at once, all requests
    /// together; a request that would exceed it is refused with 503 before its body is read.
    pub memory_budget_bytes: usize,
    /// Largest accepted image, pixels (width × height, from the PNG/JPEG header, checked before
    /// decoding).
    pub max_pixels: u64,
    /// Images decoded at once (each on its own blocking thread, never on the inference worker).
    pub decode_threads: usize,
    /// Longest accepted request target (path and query), bytes: 414 beyond.
    pub max_uri_bytes: usize,
    /// Largest accepted request head (all header lines), bytes: 431 beyond.
    pub max_header_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            memory_budget_bytes: 256 << 20,
            max_pixels: 40_000_000,
            decode_threads: 2,
            max_uri_bytes: 8 << 10,
            max_header_bytes: 32 << 10,
        }
    }
}

/// How long a connection may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Timeouts {
    /// A request head must be complete this long after the connection starts waiting for it.
    pub header: Duration,
    /// A request body must be complete this long after its head (408 otherwise).
    pub body: Duration,
    /// A connection with no request in flight on which nothing arrives for this long is closed
    /// (idle keep-alive connections, stalled request heads).
    pub idle: Duration,
    /// After the shutdown signal, requests in flight get this long; then the remaining
    /// connections are closed.
    pub shutdown: Duration,
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts {
            header: Duration::from_secs(10),
            body: Duration::from_secs(30),
            idle: Duration::from_secs(5),
            shutdown: Duration::from_secs(10),
        }
    }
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
            limits: Limits::default(),
            timeouts: Timeouts::default(),
        }
    }
}

impl ServeConfig {
    /// Refuses an unsafe or unusable configuration: a non-loopback address without a token, an
    /// empty token, zero limits or timeouts, a window of 0, a memory budget below one body. (A
    /// lag that does not fit the window needs the model: [`crate::Service::start`] checks it.)
    pub fn validate(&self) -> Result<(), ServeError> {
        let bad = |m: String| Err(ServeError::Config(m));
        if self.token.as_deref().is_some_and(|t| t.trim().is_empty()) {
            return bad("the bearer token is empty".into());
        }
        if !self.listen.ip().is_loopback() && self.token.is_none() {
            return bad(format!(
                "{} is not a loopback address: give a bearer token (--token-file) so that only \
                 clients holding it are served",
                self.listen
            ));
        }
        let l = &self.limits;
        if self.max_body_bytes == 0
            || self.queue_capacity == 0
            || self.max_sessions == 0
            || l.max_pixels == 0
            || l.decode_threads == 0
        {
            return bad(
                "body limit, queue capacity, session limit, pixel limit and decode threads must be \
                 positive"
                    .into(),
            );
        }
        if self.stream.window == Some(0) {
            return bad("--window must be at least 1 frame".into());
        }
        if l.memory_budget_bytes < self.max_body_bytes {
            return bad(format!(
                "the memory budget ({} bytes) is smaller than one body of --max-body ({} bytes)",
                l.memory_budget_bytes, self.max_body_bytes
            ));
        }
        let t = &self.timeouts;
        if [t.header, t.body, t.idle, t.shutdown, self.session_ttl].contains(&Duration::ZERO) {
            return bad("timeouts and the session TTL must be positive".into());
        }
        Ok(())
    }
}
