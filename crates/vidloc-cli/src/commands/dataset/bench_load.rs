//! `vidloc dataset bench-load`: the loader's throughput (decode, cache read, an epoch).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::dataset::{Dataset, InputMode, LoadBenchRequest, Split, bench_dataset};

use super::source::DataArgs;

#[derive(Args)]
pub(super) struct BenchLoadArgs {
    #[command(flatten)]
    dataset: DataArgs,
    /// Split to load.
    #[arg(long, default_value = "train")]
    split: Split,
    /// Input channels: rgb, rgbd or depth.
    #[arg(long, default_value = "rgb")]
    mode: InputMode,
    /// Stored (cached) resolution: frames are resized so that their shorter side is this many
    /// pixels.
    #[arg(long, default_value_t = 256)]
    shorter_side: u32,
    /// Network input: square random crop of this many pixels, with colour jitter.
    #[arg(long, default_value_t = 224)]
    crop: u32,
    /// Cache directory; default: a temporary directory removed afterwards, so that the first
    /// pass always decodes.
    #[arg(long, value_name = "DIR", alias = "cache-dir")]
    cache: Option<PathBuf>,
    /// Seed of the augmentation streams.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

pub(super) fn run(a: &BenchLoadArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open_with(&a.dataset.dir(), &a.dataset.options()?)?;
    let request = LoadBenchRequest {
        split: a.split,
        mode: a.mode,
        shorter_side: a.shorter_side,
        crop: a.crop,
        cache_dir: a.cache.clone(),
        seed: a.seed,
    };
    out!("{}", bench_dataset(&ds, &request)?.render());
    Ok(ExitCode::SUCCESS)
}
