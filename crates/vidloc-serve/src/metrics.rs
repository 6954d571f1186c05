//! Counters of the service, rendered in the Prometheus text exposition format at `/metrics`.

use std::fmt::Write;
use std::sync::atomic::{AtomicU64, Ordering};

/// Upper bounds of the latency histogram buckets, seconds.
pub const LATENCY_BUCKETS_S: [f64; 12] = [
    0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0,
];

/// Everything `/metrics` reports; all fields are updated lock-free.
#[derive(Debug, Default)]
pub struct Metrics {
    /// Frames answered with 200.
    pub frames: AtomicU64,
    /// Requests answered with a 4xx.
    pub client_errors: AtomicU64,
    /// Requests refused with 503 (queue full, too many sessions).
    pub rejected: AtomicU64,
    /// Live sessions (set by the worker).
    pub sessions: AtomicU64,
    /// The memory budget of request bodies and decoded frames, bytes.
    pub memory_budget_bytes: AtomicU64,
    /// Bytes of the budget reserved now, and the most ever reserved at once.
    pub memory_in_use_bytes: AtomicU64,
    pub memory_peak_bytes: AtomicU64,
    /// Requests refused with 503 because the memory budget was spent (counted in `rejected` too).
    pub budget_refusals: AtomicU64,
    /// Connections closed by the idle timeout.
    pub idle_closed: AtomicU64,
    /// Frame-request latency: counts per bucket (non-cumulative), then the sum in microseconds.
    buckets: [AtomicU64; LATENCY_BUCKETS_S.len() + 1],
    latency_sum_us: AtomicU64,
}

impl Metrics {
    /// Records one frame request's server-side latency.
    pub fn observe_latency(&self, seconds: f64) {
        let i = LATENCY_BUCKETS_S
            .iter()
            .position(|&b| seconds <= b)
            .unwrap_or(LATENCY_BUCKETS_S.len());
        self.buckets[i].fetch_add(1, Ordering::Relaxed);
        self.latency_sum_us
            .fetch_add((seconds * 1e6).round() as u64, Ordering::Relaxed);
    }

    /// The Prometheus text format.
    pub fn render(&self) -> String {
        let get = |a: &AtomicU64| a.load(Ordering::Relaxed);
        let mut s = String::new();
        let mut counter = |name: &str, help: &str, kind: &str, v: u64| {
            let _ = writeln!(s, "# HELP {name} {help}\n# TYPE {name} {kind}\n{name} {v}");
        };
        counter(
            "vidloc_frames_total",
            "Frames answered with a pose response.",
            "counter",
            get(&self.frames),
        );
        counter(
            "vidloc_client_errors_total",
            "Requests answered with a 4xx error.",
            "counter",
            get(&self.client_errors),
        );
        counter(
            "vidloc_rejected_total",
            "Requests refused with 503 (work queue full or session limit).",
            "counter",
            get(&self.rejected),
        );
        counter("vidloc_sessions", "Live sessions.", "gauge", get(&self.sessions));
        counter(
            "vidloc_memory_budget_bytes",
            "Bytes that request bodies and decoded frames may hold at once (--memory-budget).",
            "gauge",
            get(&self.memory_budget_bytes),
        );
        counter(
            "vidloc_memory_in_use_bytes",
            "Bytes of the memory budget reserved by requests in flight.",
            "gauge",
            get(&self.memory_in_use_bytes),
        );
        counter(
            "vidloc_memory_peak_bytes",
            "The most bytes of the memory budget ever reserved at once.",
            "gauge",
            get(&self.memory_peak_bytes),
        );
        counter(
            "vidloc_memory_refusals_total",
            "Requests refused with 503 because the memory budget was spent.",
            "counter",
            get(&self.budget_refusals),
        );
        counter(
            "vidloc_idle_closed_total",
            "Connections closed by the idle timeout.",
            "counter",
            get(&self.idle_closed),
        );
        let name = "vidloc_frame_latency_seconds";
        let _ = writeln!(
            s,
            "# HELP {name} Server-side latency of frame requests.\n# TYPE {name} histogram"
        );
        let mut cumulative = 0;
        for (i, bound) in LATENCY_BUCKETS_S.iter().enumerate() {
            cumulative += get(&self.buckets[i]);
            let _ = writeln!(s, "{name}_bucket{{le=\"{bound}\"}} {cumulative}");
        }
        cumulative += get(&self.buckets[LATENCY_BUCKETS_S.len()]);
        let _ = writeln!(s, "{name}_bucket{{le=\"+Inf\"}} {cumulative}");
        let _ = writeln!(s, "{name}_sum {}", get(&self.latency_sum_us) as f64 / 1e6);
        let _ = writeln!(s, "{name}_count {cumulative}");
        s
    }
}
