//! The files of a run directory and atomic checkpoints.
//!
//! ```text
//! RUN_DIR/
//!   config.toml          resolved configuration
//!   pose_stats.json      translation mean/std of the frames trained on
//!   metrics.jsonl        one JSON object per finished epoch
//!   train.log            human-readable log
//!   lens.json            the training camera's lens, where it is not a pinhole
//!   checksums.json       sizes and digests of config.toml, pose_stats.json, lens.json
//!   checkpoints/last/    after every epoch: model.bpk, optimizer.bpk, state.json, checksums.json
//!   checkpoints/best/    the epoch with the lowest validation median translation error
//! ```
//!
//! A checkpoint is written into `NAME.tmp/`, made durable (one `syncfs`), then the old `NAME/` is
//! renamed to `NAME.old/`, `NAME.tmp/` to `NAME/`, and `NAME.old/` removed. At every instant
//! either `NAME/` or `NAME.old/` is a complete checkpoint, and [`existing`] finds it.
//! `state.json` marks a checkpoint complete.
//!
//! **Integrity.** Every file that a later run or prediction loads is listed with its size and
//! XXH3-128 digest in its directory's `checksums.json` ([`vidloc_data::integrity::Manifest`]), and
//! each loader here checks its file first: a flipped byte, a truncation or bytes appended are a
//! "checksum mismatch" error naming the file. A run written before checksums existed (no
//! `checksums.json`) loads with a warning.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use serde::{Deserialize, Serialize};

use vidloc_data::atomic::{Commit, publish_dir};
use vidloc_data::integrity::{Manifest, Verified};

use crate::model::Network;

/// `config.toml`.
pub const CONFIG_FILE: &str = "config.toml";
/// `pose_stats.json`.
pub const POSE_STATS_FILE: &str = "pose_stats.json";
/// `metrics.jsonl`.
pub const METRICS_FILE: &str = "metrics.jsonl";
/// `lens.json`: the training data's colour camera where it is not a pinhole
/// ([`vidloc_data::lens::CameraLens`]), so prediction undistorts new frames from that camera.
pub const LENS_FILE: &str = "lens.json";
/// `train.log`.
pub const LOG_FILE: &str = "train.log";
/// Checkpoint written after every epoch.
pub const LAST: &str = "last";
/// Checkpoint of the best validation epoch.
pub const BEST: &str = "best";

const MODEL_FILE: &str = "model.bpk";
const OPTIMIZER_FILE: &str = "optimizer.bpk";
const STATE_FILE: &str = "state.json";

/// Training progress stored with a checkpoint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CheckpointState {
    /// Epochs completed (the checkpoint holds the weights after epoch `epochs_done`).
    pub epochs_done: usize,
    /// Best validation median translation error so far (metres) and its epoch.
    pub best: Option<(f64, usize)>,
    /// Depth PNG units per metre of the training dataset (for depth input at prediction).
    pub depth_units_per_metre: f64,
}

/// A checkpoint that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {reason}")]
    Io { path: PathBuf, reason: String },
    /// A file that fails its checksum, or a manifest that cannot be read.
    #[error(transparent)]
    Integrity(#[from] vidloc_data::DataError),
}

/// The run-level files listed in the run's `checksums.json` (those that exist).
const RUN_FILES: [&str; 3] = [CONFIG_FILE, POSE_STATS_FILE, LENS_FILE];

fn io_error(path: &Path, e: impl std::fmt::Display) -> CheckpointError {
    CheckpointError::Io {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn checkpoints_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoints")
}

/// The directory of complete checkpoint `name` (`last` or `best`), if there is one.
pub fn existing(run_dir: &Path, name: &str) -> Option<PathBuf> {
    let dir = checkpoints_dir(run_dir);
    [dir.join(name), dir.join(format!("{name}.old"))]
        .into_iter()
        .find(|d| d.join(STATE_FILE).is_file())
}

/// The model file of the checkpoint a later run starts from: `best` if there is one, else
/// `last`.
pub fn source_model(run_dir: &Path) -> Option<PathBuf> {
    existing(run_dir, BEST)
        .or_else(|| existing(run_dir, LAST))
        .map(|dir| dir.join(MODEL_FILE))
}

/// Writes checkpoint `name` atomically (see the module docs).
pub fn save(
    run_dir: &Path,
    name: &str,
    network: &Network,
    optimizer: &ModuleOptimizer,
    state: &CheckpointState,
) -> Result<(), CheckpointError> {
    let dir = checkpoints_dir(run_dir);
    let tmp = dir.join(format!("{name}.tmp"));
    let old = dir.join(format!("{name}.old"));
    let target = dir.join(name);
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(|e| io_error(&tmp, e))?;
    }
    std::fs::create_dir_all(&tmp).map_err(|e| io_error(&tmp, e))?;
    save_network(&tmp.join(MODEL_FILE), network)?;
    let optim_path = tmp.join(OPTIMIZER_FILE);
    optimizer
        .save(&optim_path)
        .map_err(|e| io_error(&optim_path, e))?;
    let state_path = tmp.join(STATE_FILE);
    let json = serde_json::to_string_pretty(state).map_err(|e| io_error(&state_path, e))?;
    vidloc_data::atomic::write_committed(&state_path, Commit::Staged, |w| w.write_all(json.as_bytes()))
        .map_err(|e| io_error(&state_path, e))?;
    Manifest::of(&tmp, &[MODEL_FILE, OPTIMIZER_FILE, STATE_FILE])?.write(&tmp, Commit::Staged)?;
    publish_dir(&tmp, &target, Some(&old)).map_err(|e| io_error(&target, e))?;
    Ok(())
}

/// Writes the weights of `network` to `path` (a checkpoint's `model.bpk`; [`save`] writes it
/// inside the checkpoint's temporary directory, which is what makes it atomic).
pub fn save_network(path: &Path, network: &Network) -> Result<(), CheckpointError> {
    network
        .clone()
        .into_record()
        .save(path)
        .map_err(|e| io_error(path, e))
}

/// The model file of the checkpoint in `checkpoint_dir` (what [`load_network`] reads).
pub fn model_file(checkpoint_dir: &Path) -> PathBuf {
    checkpoint_dir.join(MODEL_FILE)
}

/// The progress record of the checkpoint in `checkpoint_dir` (what [`read_state`] reads).
pub fn state_file(checkpoint_dir: &Path) -> PathBuf {
    checkpoint_dir.join(STATE_FILE)
}

/// Writes the run directory's `checksums.json` over the run-level files that exist now
/// ([`RUN_FILES`]); training calls it once they are all written.
pub fn seal_run(run_dir: &Path) -> Result<(), CheckpointError> {
    let present: Vec<&str> = RUN_FILES
        .into_iter()
        .filter(|name| run_dir.join(name).is_file())
        .collect();
    Manifest::of(run_dir, &present)?.write(run_dir, Commit::Atomic)?;
    Ok(())
}

/// Checks every file the run directory's `checksums.json` lists (see the module docs); `Ok` with
/// [`Verified::NoManifest`] for a run written before checksums existed, after printing a warning.
pub fn verify_run(run_dir: &Path) -> Result<Verified, CheckpointError> {
    let Some(manifest) = Manifest::read(run_dir)? else {
        // Not a run at all: the loader that follows names what is missing.
        if run_dir.join(CONFIG_FILE).is_file() {
            warn_unchecked(run_dir);
        }
        return Ok(Verified::NoManifest);
    };
    manifest.check_all(run_dir)?;
    Ok(Verified::Checked)
}

fn warn_unchecked(dir: &Path) {
    eprintln!(
        "warning: {}: no checksums.json (written before vidloc checked its files); loaded without an \
         integrity check",
        dir.display()
    );
}

/// Checks `name` in the checkpoint `dir` against its manifest (a warning where there is none).
fn verify(dir: &Path, name: &str) -> Result<(), CheckpointError> {
    if Manifest::verify_file(dir, name)? == Verified::NoManifest
        && name == STATE_FILE
        && dir.join(name).is_file()
    {
        // Once per checkpoint: every load reads state.json.
        warn_unchecked(dir);
    }
    Ok(())
}

/// Reads the progress record of the checkpoint in `checkpoint_dir`.
pub fn read_state(checkpoint_dir: &Path) -> Result<CheckpointState, CheckpointError> {
    let path = checkpoint_dir.join(STATE_FILE);
    verify(checkpoint_dir, STATE_FILE)?;
    let text = std::fs::read_to_string(&path).map_err(|e| io_error(&path, e))?;
    serde_json::from_str(&text).map_err(|e| io_error(&path, e))
}

/// Loads the weights of the checkpoint in `checkpoint_dir` into `network` (same architecture).
pub fn load_network(checkpoint_dir: &Path, network: Network) -> Result<Network, CheckpointError> {
    let path = checkpoint_dir.join(MODEL_FILE);
    verify(checkpoint_dir, MODEL_FILE)?;
    network.try_load_file(&path).map_err(|e| {
        io_error(
            &path,
            format!("{e} (does config.toml describe the network that was saved?)"),
        )
    })
}

/// Loads the optimizer state of the checkpoint in `checkpoint_dir`.
pub fn load_optimizer(
    checkpoint_dir: &Path,
    optimizer: ModuleOptimizer,
) -> Result<ModuleOptimizer, CheckpointError> {
    let path = checkpoint_dir.join(OPTIMIZER_FILE);
    verify(checkpoint_dir, OPTIMIZER_FILE)?;
    optimizer.load(&path).map_err(|e| io_error(&path, e))
}
