//! `vidloc bench`: times the reference workloads (the shapes of peer-bench/bench.py) on burn's
//! Flex CPU backend (or the `--device` chosen) and, where PyTorch is available, runs bench.py in
//! the same go, group by group right after ours, and prints PyTorch-median / ours per workload
//! (> 1 means vidloc is faster; with `--rounds N`, the median ratio over N rounds). Our JSON
//! lines carry the device they ran on (`"device"`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, ValueEnum};
use vidloc_app::bench::{
    BenchSettings, Event, Peer, WorkloadGroup, compare, comparison_json_line, comparison_table,
    ours_json_line, peer_json_line, peer_python,
};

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
    #[arg(long, value_name = "FILE")]
    python: Option<PathBuf>,
    /// Directory holding the PyTorch peer benchmark (bench.py and models.py).
    #[arg(long, value_name = "DIR", default_value = "../shared/peer-bench")]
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
    let python = match peer_python(args.python.as_deref(), &args.peer_bench, args.no_peer)? {
        Peer::Python(python) => Some(python),
        Peer::Skipped(note) => {
            if let Some(note) = note {
                eprintln!("note: {note}");
            }
            None
        }
    };
    let selected = args.device.select()?;
    let rounds = args.rounds as usize;
    let peer = python.as_deref().map(|p| (p, args.peer_bench.as_path()));
    let comparisons =
        compare::<anyhow::Error>(&groups, &settings, rounds, &selected.device, peer, &mut |event| {
            match event {
                Event::Ours(r) => outln!("{}", ours_json_line(r, &selected)),
                Event::PeerStarting { group, round } => eprintln!(
                    "running the PyTorch peer benchmark ({}, round {} of {rounds}) with {} …",
                    group.as_str(),
                    round + 1,
                    python
                        .as_deref()
                        .map(|p| p.display().to_string())
                        .unwrap_or_default()
                ),
                Event::Peer(p) => outln!("{}", peer_json_line(p)),
            }
            Ok(())
        })?;
    if python.is_none() {
        return Ok(ExitCode::SUCCESS);
    }
    eprint!("{}", comparison_table(&comparisons, rounds));
    for c in &comparisons {
        outln!("{}", comparison_json_line(c, rounds, &selected.description));
    }
    Ok(ExitCode::SUCCESS)
}
