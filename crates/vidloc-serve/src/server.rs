//! Connections and their timeouts. `axum::serve` sets no header-read timeout and waits for
//! every connection at shutdown, so 3000 half-sent requests stayed open for good and one partial
//! request kept the server alive 20 s after SIGTERM. This accept loop serves each connection
//! with hyper's HTTP/1 builder and:
//!
//! - a **header timeout** (hyper's `header_read_timeout`: a head must be complete in time);
//! - an **idle timeout**: a watchdog closes a connection with no request in flight on which
//!   nothing arrived for [`Timeouts::idle`] (idle keep-alive, a stalled head);
//! - the **body timeout** is the handlers' ([`crate::limits::read_body`], 408);
//! - a **shutdown deadline**: on the shutdown signal the listener closes, connections finish
//!   their requests in flight (hyper-util's graceful shutdown), and whatever is still open after
//!   [`Timeouts::shutdown`] is closed.

use std::future::Future;
use std::pin::Pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::Router;
use hyper::body::Incoming;
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::server::graceful::GracefulShutdown;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::task::JoinSet;
use tower_service::Service;

use crate::config::Timeouts;
use crate::metrics::Metrics;

/// Largest request head hyper buffers, bytes; heads under it but over
/// [`crate::Limits::max_header_bytes`] get the service's JSON 431.
const MAX_BUFFERED_HEAD: usize = 1 << 20;

/// When a connection last received bytes, and how many requests it has in flight.
struct Activity {
    opened: Instant,
    last_read_ms: AtomicU64,
    in_flight: AtomicUsize,
}

impl Activity {
    fn new() -> Activity {
        Activity {
            opened: Instant::now(),
            last_read_ms: AtomicU64::new(0),
            in_flight: AtomicUsize::new(0),
        }
    }

    fn touch(&self) {
        let ms = self.opened.elapsed().as_millis() as u64;
        self.last_read_ms.store(ms, Ordering::Relaxed);
    }

    /// How long the connection has been idle, or `None` while a request is in flight.
    fn idle_for(&self) -> Option<Duration> {
        if self.in_flight.load(Ordering::Acquire) > 0 {
            return None;
        }
        let now = self.opened.elapsed().as_millis() as u64;
        Some(Duration::from_millis(
            now.saturating_sub(self.last_read_ms.load(Ordering::Relaxed)),
        ))
    }
}

/// A stream that records when it last received bytes.
struct Watched {
    stream: TcpStream,
    activity: Arc<Activity>,
}

impl AsyncRead for Watched {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let this = self.get_mut();
        let before = buf.filled().len();
        let result = Pin::new(&mut this.stream).poll_read(cx, buf);
        if buf.filled().len() > before {
            this.activity.touch();
        }
        result
    }
}

impl AsyncWrite for Watched {
    fn poll_write(self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<std::io::Result<usize>> {
        Pin::new(&mut self.get_mut().stream).poll_write(cx, buf)
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.get_mut().stream).poll_shutdown(cx)
    }
}

/// Counts a request in flight on its connection while it lives.
struct InFlight(Arc<Activity>);

impl InFlight {
    fn new(activity: &Arc<Activity>) -> InFlight {
        activity.in_flight.fetch_add(1, Ordering::AcqRel);
        InFlight(activity.clone())
    }
}

impl Drop for InFlight {
    fn drop(&mut self) {
        // The answer was just handed to hyper: the idle clock restarts from here.
        self.0.touch();
        self.0.in_flight.fetch_sub(1, Ordering::AcqRel);
    }
}

/// Serves `app` on `listener` until `shutdown` completes, then drains as the module says.
pub(crate) async fn run(
    listener: TcpListener,
    app: Router,
    timeouts: Timeouts,
    metrics: Arc<Metrics>,
    shutdown: impl Future<Output = ()> + Send + 'static,
) {
    let mut builder = hyper::server::conn::http1::Builder::new();
    builder
        .timer(TokioTimer::new())
        .header_read_timeout(timeouts.header)
        .keep_alive(true)
        .max_buf_size(MAX_BUFFERED_HEAD)
        .max_headers(1000);
    let graceful = GracefulShutdown::new();
    let mut connections = JoinSet::new();
    tokio::pin!(shutdown);
    loop {
        let accepted = tokio::select! {
            accepted = listener.accept() => accepted,
            () = &mut shutdown => break,
        };
        while connections.try_join_next().is_some() {}
        let stream = match accepted {
            Ok((stream, _)) => stream,
            Err(_) => {
                // Out of file descriptors, or a connection reset before it was accepted: the
                // listener itself is fine; pause so that a persistent error does not spin.
                tokio::time::sleep(Duration::from_millis(20)).await;
                continue;
            }
        };
        let _ = stream.set_nodelay(true);
        let activity = Arc::new(Activity::new());
        let io = TokioIo::new(Watched {
            stream,
            activity: activity.clone(),
        });
        let service = {
            let app = app.clone();
            let activity = activity.clone();
            hyper::service::service_fn(move |request: hyper::Request<Incoming>| {
                let guard = InFlight::new(&activity);
                let mut app = app.clone();
                async move {
                    let response = app.call(request).await;
                    drop(guard);
                    response
                }
            })
        };
        let connection = graceful.watch(builder.serve_connection(io, service));
        let metrics = metrics.clone();
        connections.spawn(async move {
            tokio::pin!(connection);
            let check = (timeouts.idle / 4).clamp(Duration::from_millis(10), Duration::from_secs(1));
            loop {
                tokio::select! {
                    _ = &mut connection => return,
                    () = tokio::time::sleep(check) => {
                        if activity.idle_for().is_some_and(|idle| idle >= timeouts.idle) {
                            metrics.idle_closed.fetch_add(1, Ordering::Relaxed);
                            return;
                        }
                    }
                }
            }
        });
    }
    drop(listener);
    let drained = tokio::time::timeout(timeouts.shutdown, graceful.shutdown()).await;
    if drained.is_err() {
        connections.abort_all();
    }
    while connections.join_next().await.is_some() {}
}
