//! Reference workloads timed the same way as `peer-bench/bench.py` (PyTorch), so the two can be
//! compared line by line: identical workload names and shapes, the same warm-up and repetition
//! counts, min and median wall time per call, throughput = batch / median. `vidloc bench`
//! (vidloc-app) runs PyTorch's side beside them and prints the ratios.

mod conv;
mod lstm;
mod timing;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

pub use timing::{BenchResult, median, time_workload};

/// Which group of workloads to run (bench.py's command-line words).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WorkloadGroup {
    /// Small CNN forward b32 / b1 and train step b32 at 96×96.
    Small,
    /// GoogLeNet forward b8 / b1 and train step b8 at 224×224.
    Googlenet,
    /// EfficientNet-Lite0 (features pooled to 1280) forward b8 / b1 and train step b8 at 224×224.
    Efficientnet,
    /// BiLSTM 1024 and 256 → 256×2, T = 20 and 200, batch 4, forward and forward+backward.
    Lstm,
}

impl WorkloadGroup {
    pub const ALL: [WorkloadGroup; 4] = [
        WorkloadGroup::Small,
        WorkloadGroup::Googlenet,
        WorkloadGroup::Efficientnet,
        WorkloadGroup::Lstm,
    ];

    /// The argument bench.py takes for this group.
    pub fn as_str(self) -> &'static str {
        match self {
            WorkloadGroup::Small => "small",
            WorkloadGroup::Googlenet => "googlenet",
            WorkloadGroup::Efficientnet => "efficientnet",
            WorkloadGroup::Lstm => "lstm",
        }
    }
}

/// Repetition counts, as bench.py's `REPS` (forward and small-CNN train) and its fixed 3
/// repetitions for the GoogLeNet and EfficientNet train steps.
#[derive(Clone, Copy, Debug)]
pub struct BenchSettings {
    pub reps: usize,
    pub large_train_reps: usize,
}

impl Default for BenchSettings {
    fn default() -> Self {
        BenchSettings {
            reps: 5,
            large_train_reps: 3,
        }
    }
}

/// Runs one group on `device` (see [`crate::device`]; Flex unless a GPU was chosen), calling
/// `report` after each workload.
pub fn run_group(
    group: WorkloadGroup,
    settings: &BenchSettings,
    device: &Device,
    report: &mut dyn FnMut(&BenchResult),
) {
    match group {
        WorkloadGroup::Small => conv::small_cnn(settings, device, report),
        WorkloadGroup::Googlenet => conv::googlenet(settings, device, report),
        WorkloadGroup::Efficientnet => conv::efficientnet(settings, device, report),
        WorkloadGroup::Lstm => lstm::bilstm(settings, device, report),
    }
}
