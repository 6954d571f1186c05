//! The state every handler shares: the worker's job queue, the limits and the memory budget.

use std::sync::Arc;

use tokio::sync::mpsc;

use crate::config::{Limits, Timeouts};
use crate::decode::Decoder;
use crate::limits::MemoryBudget;
use crate::metrics::Metrics;
use crate::worker::Job;

/// Shared by the handlers.
pub(crate) struct AppState {
    pub(crate) jobs: mpsc::Sender<Job>,
    pub(crate) metrics: Arc<Metrics>,
    pub(crate) token: Option<String>,
    pub(crate) lag: usize,
    pub(crate) window: Option<usize>,
    pub(crate) max_body_bytes: usize,
    pub(crate) limits: Limits,
    pub(crate) timeouts: Timeouts,
    pub(crate) budget: MemoryBudget,
    pub(crate) decoder: Decoder,
}
