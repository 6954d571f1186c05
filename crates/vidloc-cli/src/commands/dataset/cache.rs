//! `vidloc dataset cache`: list a cache directory's entries and remove the useless ones (the work
//! is in `vidloc_app::dataset::cache_report`).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use vidloc_app::dataset::{CacheCleanup, Dataset, cache_report};

use super::source::DataArgs;

#[derive(Args)]
pub(super) struct CacheArgs {
    #[command(flatten)]
    dataset: DataArgs,
    /// Cache directory, as given to `train --cache` (default: <dataset>/.vidloc-cache).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Remove the stale entries (built from files that have changed since), the orphaned ones
    /// (their dataset or a file gone) and killed writers' temporaries.
    #[arg(long)]
    clean: bool,
    /// With --clean: remove every entry, current ones too.
    #[arg(long, requires = "clean")]
    all: bool,
}

pub(super) fn run(a: &CacheArgs) -> anyhow::Result<ExitCode> {
    let ds = Dataset::open_with(&a.dataset.dir(), &a.dataset.options()?)?;
    let cleanup = match (a.clean, a.all) {
        (false, _) => CacheCleanup::Keep,
        (true, false) => CacheCleanup::Waste,
        (true, true) => CacheCleanup::All,
    };
    out!("{}", cache_report(&ds, a.cache.as_deref(), cleanup)?);
    Ok(ExitCode::SUCCESS)
}
