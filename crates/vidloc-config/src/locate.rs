//! Where a config's `model.weights` file is found, so that a shipped config works from any
//! working directory and a user fetches the pretrained weights once per machine, not once per
//! checkout.
//!
//! A relative `model.weights` is looked for, in order:
//! 1. relative to the directory of the config file that names it;
//! 2. relative to the working directory (how configs were read before: `.weights/…` in a checkout);
//! 3. in `$VIDLOC_WEIGHTS` (a directory), under the path as written and under its file name;
//! 4. in the per-user cache, `$XDG_CACHE_HOME/vidloc/weights` (default `~/.cache/vidloc/weights`),
//!    the same two ways — what `scripts/fetch-weights.sh` fills.
//!
//! The first that exists wins and the run records it as an absolute path in its `config.toml`.
//! When none exists the error lists every place looked at.

use std::path::{Path, PathBuf};

/// `model.weights` found nowhere.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "model.weights {}: no such file; looked at {} (fetch it with scripts/fetch-weights.sh, or set $VIDLOC_WEIGHTS to its directory)",
    .wanted.display(),
    .looked.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
)]
pub struct WeightsNotFound {
    /// The path as the config names it.
    pub wanted: PathBuf,
    /// Every candidate, in search order.
    pub looked: Vec<PathBuf>,
}

/// The per-user weights cache: `$XDG_CACHE_HOME/vidloc/weights`, else `~/.cache/vidloc/weights`.
pub fn user_cache_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME")
                .filter(|v| !v.is_empty())
                .map(|h| PathBuf::from(h).join(".cache"))
        })?;
    Some(base.join("vidloc").join("weights"))
}

/// The places `wanted` is looked for (see the module doc), `config_dir` being the directory of
/// the config file that names it.
pub fn candidates(wanted: &Path, config_dir: Option<&Path>) -> Vec<PathBuf> {
    if wanted.is_absolute() {
        return vec![wanted.to_path_buf()];
    }
    let mut out = Vec::new();
    if let Some(dir) = config_dir {
        out.push(dir.join(wanted));
    }
    out.push(wanted.to_path_buf());
    let dirs = std::env::var_os("VIDLOC_WEIGHTS")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .into_iter()
        .chain(user_cache_dir());
    for dir in dirs {
        out.push(dir.join(wanted));
        if let Some(name) = wanted.file_name() {
            out.push(dir.join(name));
        }
    }
    out.dedup();
    out
}

/// The first existing candidate for `wanted`, made absolute.
pub fn locate(wanted: &Path, config_dir: Option<&Path>) -> Result<PathBuf, WeightsNotFound> {
    let looked = candidates(wanted, config_dir);
    match looked.iter().find(|p| p.is_file()) {
        Some(found) => Ok(std::path::absolute(found).unwrap_or_else(|_| found.clone())),
        None => Err(WeightsNotFound {
            wanted: wanted.to_path_buf(),
            looked,
        }),
    }
}
