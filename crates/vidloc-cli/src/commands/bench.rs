//! `vidloc bench`: times the reference workloads (the shapes of peer-bench/bench.py) on burn's
//! Flex CPU backend (or the `--device` chosen) and, where PyTorch is available, runs bench.py in
//! the same go, group by group right after ours, and prints PyTorch-median / ours per workload
//! (> 1 means vidloc is faster; with `--rounds N`, the median ratio over N rounds). Our JSON
//! lines carry the device they ran on (`"device"`).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::bail;
use clap::{Args, ValueEnum};
use vidloc_nn::bench::peer::python_has_torch;
use vidloc_nn::bench::{BenchResult, BenchSettings, Event, WorkloadGroup, compare};
use vidloc_nn::device::SelectedDevice;

use super::device::DeviceArgs;

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Group {
    /// Small CNN: forward b32 and b1, train step b32, at 96×96.
    Small,
    /// GoogLeNet: forward b8 and b1, train step b8, at 224×224.
    Googlenet,
    /// EfficientNet-Lite0 (1280 pooled features): forward b8 and b1, train step b8, at 224×224.
    Efficientnet,
    /// Fused BiLSTM 1024/256 → 2×256, T = 20 and 200, batch 4: forward, forward+backward.
    Lstm,
}

impl From<Group> for WorkloadGroup {
    fn from(g: Group) -> Self {
        match g {
            Group::Small => WorkloadGroup::Small,
            Group::Googlenet => WorkloadGroup::Googlenet,
            Group::Efficientnet => WorkloadGroup::Efficientnet,
            Group::Lstm => WorkloadGroup::Lstm,
        }
    }
}

/// Time the reference workloads (on the CPU unless --device says otherwise), side by side with
/// PyTorch when it is installed.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Run only this workload group; repeat the flag for several. Default: all groups.
    #[arg(long = "workload", value_enum)]
    workloads: Vec<Group>,
    /// Timed repetitions per workload (bench.py's REPS; as there, the GoogLeNet train step
    /// and EfficientNet train steps always take 3).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u64).range(1..))]
    reps: u64,
    /// Python interpreter with torch for the peer benchmark. Default: `python3`, used only if
    /// it can import torch.
    #[arg(long)]
    python: Option<PathBuf>,
    /// Directory holding the PyTorch peer benchmark (bench.py and models.py).
    #[arg(long, default_value = "../shared/peer-bench")]
    peer_bench: PathBuf,
    /// Do not run the PyTorch peer benchmark.
    #[arg(long)]
    no_peer: bool,
    /// Repeat the whole comparison this many times and report each workload's median ratio
    /// over the rounds (ours and PyTorch's alternate per workload group in every round).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    rounds: u64,
    #[command(flatten)]
    device: DeviceArgs,
}

fn print_json(value: &impl serde::Serialize) -> anyhow::Result<()> {
    outln!("{}", serde_json::to_string(value)?);
    Ok(())
}

/// `fw` of our results on a GPU (bench.py's schema; Flex results keep the timing module's).
const FRAMEWORK_WGPU: &str = "vidloc-burn-wgpu";

/// One of our results as printed: bench.py's fields plus the device it ran on.
fn print_ours(result: &BenchResult, device: &SelectedDevice) -> anyhow::Result<()> {
    let mut value = serde_json::to_value(result)?;
    value["device"] = device.description.clone().into();
    print_json(&value)
}

/// The interpreter to run bench.py with, or None (with the reason on stderr) to skip it.
fn peer_python(args: &BenchArgs) -> anyhow::Result<Option<PathBuf>> {
    if args.no_peer {
        return Ok(None);
    }
    let script = args.peer_bench.join("bench.py");
    match &args.python {
        Some(python) => {
            if !python_has_torch(python) {
                bail!("{}: cannot import torch (needed by --python)", python.display());
            }
            if !script.is_file() {
                bail!(
                    "{}: peer benchmark not found (set --peer-bench)",
                    script.display()
                );
            }
            Ok(Some(python.clone()))
        }
        None => {
            let python = PathBuf::from("python3");
            if !python_has_torch(&python) {
                eprintln!("note: peer benchmark skipped: python3 cannot import torch (use --python PATH)");
                Ok(None)
            } else if !script.is_file() {
                eprintln!(
                    "note: peer benchmark skipped: {} not found (use --peer-bench DIR)",
                    script.display()
                );
                Ok(None)
            } else {
                Ok(Some(python))
            }
        }
    }
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let groups: Vec<WorkloadGroup> = if args.workloads.is_empty() {
        WorkloadGroup::ALL.to_vec()
    } else {
        args.workloads.iter().map(|&g| g.into()).collect()
    };
    let settings = BenchSettings {
        reps: args.reps as usize,
        ..BenchSettings::default()
    };
    let python = peer_python(&args)?;
    let selected = args.device.select()?;
    let rounds = args.rounds as usize;
    let peer = python.as_deref().map(|p| (p, args.peer_bench.as_path()));
    let comparisons = compare::<anyhow::Error>(
        &groups,
        &settings,
        rounds,
        &selected.device,
        peer,
        &mut |event| match event {
            Event::Ours(r) => {
                let mut r = r.clone();
                if selected.is_gpu() {
                    r.fw = FRAMEWORK_WGPU.to_string();
                }
                print_ours(&r, &selected)
            }
            Event::PeerStarting { group, round } => {
                eprintln!(
                    "running the PyTorch peer benchmark ({}, round {} of {rounds}) with {} …",
                    group.as_str(),
                    round + 1,
                    python
                        .as_deref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default()
                );
                Ok(())
            }
            Event::Peer(p) => print_json(p),
        },
    )?;
    if python.is_none() {
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!(
        "{:<28} {:>12} {:>12} {:>9} {:>12} {:>12} {:>9}{}",
        "workload",
        "pytorch med",
        "vidloc med",
        "ratio med",
        "pytorch min",
        "vidloc min",
        "ratio min",
        if rounds > 1 { "  (medians over rounds)" } else { "" }
    );
    let round3 = |x: f64| (x * 1000.0).round() / 1000.0;
    for c in &comparisons {
        eprintln!(
            "{:<28} {:>12.2} {:>12.2} {:>9.2} {:>12.2} {:>12.2} {:>9.2}",
            c.workload,
            c.pytorch_med_ms,
            c.ours_med_ms,
            c.ratio_med,
            c.pytorch_min_ms,
            c.ours_min_ms,
            c.ratio_min
        );
        print_json(&serde_json::json!({
            "wl": c.workload,
            "rounds": rounds,
            "pytorch_med_ms": c.pytorch_med_ms,
            "ours_med_ms": c.ours_med_ms,
            "ratio_pytorch_over_ours": round3(c.ratio_med),
            "ratios_per_round": c.ratios_per_round.iter().map(|&x| round3(x)).collect::<Vec<_>>(),
            "pytorch_min_ms": c.pytorch_min_ms,
            "ours_min_ms": c.ours_min_ms,
            "ratio_min_pytorch_over_ours": round3(c.ratio_min),
            "device": selected.description,
        }))?;
    }
    Ok(ExitCode::SUCCESS)
}
