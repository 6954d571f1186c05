//! `vidloc dataset cache`: what a dataset's cache directory holds (decoded frames, backbone
//! features), judged against the dataset as it is now, and its cleanup.

use std::path::Path;

use vidloc_cache::inventory::CacheInventory;
pub use vidloc_cache::inventory::default_cache_dir;
use vidloc_data::{DataError, Dataset};

/// What [`cache_report`] removes after listing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CacheCleanup {
    /// Nothing: the listing only.
    Keep,
    /// The stale, orphaned and partial entries.
    Waste,
    /// Every entry.
    All,
}

/// Lists `dir` (default [`default_cache_dir`]) against `dataset`, then removes what `cleanup`
/// says; the listing and, when something was removed, a line saying how much.
pub fn cache_report(
    dataset: &Dataset,
    dir: Option<&Path>,
    cleanup: CacheCleanup,
) -> Result<String, DataError> {
    let dir = dir.map_or_else(|| default_cache_dir(dataset), Path::to_path_buf);
    let inventory = CacheInventory::scan(&dir, dataset)?;
    let mut report = inventory.render();
    let cleaned = match cleanup {
        CacheCleanup::Keep => return Ok(report),
        CacheCleanup::Waste => inventory.clean(false)?,
        CacheCleanup::All => inventory.clean(true)?,
    };
    report += &format!("{cleaned}\n");
    Ok(report)
}
