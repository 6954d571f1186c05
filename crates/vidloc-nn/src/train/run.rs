//! The training loop: epochs of Adam steps over shuffled samples (back-propagation through time
//! over whole clips for VidLoc), validation after every epoch, checkpoints, metrics, resume.
//!
//! Reproducibility: the initial weights come from the device generator seeded with `seed`; the
//! sample order, augmentation draws and dropout masks of epoch `e` come from generators seeded
//! with `(seed, e)` and reset at the start of the epoch. A resumed run therefore repeats the
//! interrupted epoch exactly as an uninterrupted run would have run it.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use indicatif::ProgressBar;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use vidloc_cache::CacheStatus;
use vidloc_data::{DataError, Dataset, PoseStats};
use vidloc_geometry::{ErrorSummary, frame_error};

use crate::backbone::{Backbone, BackboneConfig};
use crate::checkpoint::{self, CheckpointError, CheckpointState};
use crate::config::{CheckpointChoice, ConfigError, TrainConfig};
use crate::heads::Stochastic;
use crate::inference::{FrameSource, InferenceError, TrainedModel};
use crate::loss::{LossWeights, mixture_nll, pose_loss};
use crate::model::{Network, SequenceOutput};
use crate::pipeline;
use crate::train::features;
use crate::train::metrics::{self, EpochMetrics, RunLog};
use crate::train::samples::{self, EpochData, ValidationSet};
use crate::weights::load_pretrained;
use vidloc_ops::adam::FusedAdam;

/// How to run a training.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// The run directory (created if missing).
    pub run_dir: PathBuf,
    /// Continue from `RUN_DIR/checkpoints/last` (the config must equal `RUN_DIR/config.toml`); a
    /// run killed before its first checkpoint starts again from epoch 1.
    pub resume: bool,
    /// Draw progress bars and echo the log on stderr.
    pub progress: bool,
    /// Where decoded frames are cached (default `<dataset>/.vidloc-cache`).
    pub cache_dir: Option<PathBuf>,
    /// Set from another thread to stop the training before its next Adam step (the Python
    /// bindings' Ctrl-C): [`train`] returns [`TrainError::Interrupted`], the checkpoints of the
    /// finished epochs stay, and `resume` repeats the interrupted epoch.
    pub stop: Option<Arc<AtomicBool>>,
}

/// Why training stopped.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Data(#[from] DataError),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Predict(#[from] InferenceError),
    #[error("{path}: {reason}")]
    Run { path: PathBuf, reason: String },
    #[error("pretrained weights: {0}")]
    Weights(String),
    #[error("{}: training interrupted in epoch {epoch}; the checkpoint of the last finished epoch is kept (resume to continue)", run.display())]
    Interrupted { run: PathBuf, epoch: usize },
}

fn run_error(path: &Path, reason: impl Into<String>) -> TrainError {
    TrainError::Run {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

/// What a finished training produced.
#[derive(Debug, Clone)]
pub struct TrainOutcome {
    /// Every epoch's metrics (including epochs from before a resume).
    pub epochs: Vec<EpochMetrics>,
    /// Whether the frames were decoded in this run or read from the cache.
    pub cache_status: CacheStatus,
}

/// The most validations of one run. A run of many short epochs (a small capture under
/// `train.min_steps`: 700 epochs of one step each) validates every `⌈epochs / 100⌉`-th epoch and
/// the last, so that its time goes into Adam steps rather than into validating after each one
/// (kitti_seq2, 36 frames: 161 s for 700 steps when every epoch validated). Runs of at most 100
/// epochs validate after every epoch, as before.
const MAX_VALIDATIONS: usize = 100;

/// The seed of epoch `epoch`'s generators.
fn epoch_seed(seed: u64, epoch: usize) -> u64 {
    seed ^ (epoch as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Trains `config` into `options.run_dir` on `device` (a plain device; autodiff is added here).
pub fn train(
    config: TrainConfig,
    options: &TrainOptions,
    device: &Device,
) -> Result<TrainOutcome, TrainError> {
    let run_dir = &options.run_dir;
    let config_before = config.clone();
    let config_path = run_dir.join(checkpoint::CONFIG_FILE);
    let metrics_path = run_dir.join(checkpoint::METRICS_FILE);
    let stats_path = run_dir.join(checkpoint::POSE_STATS_FILE);

    // The dataset first: a run that cannot read its data leaves nothing behind, and the crop is
    // resolved from the frames before the configuration is recorded.
    let dataset = Dataset::open(&config.data.path)?;
    let config = resolve_for_data(config, &dataset)?;
    let has_checkpoint = checkpoint::existing(run_dir, checkpoint::LAST).is_some()
        || checkpoint::existing(run_dir, checkpoint::BEST).is_some();

    // `--resume` on a run killed before its first checkpoint (or before it wrote config.toml)
    // starts that run afresh: its epochs are a function of the seed, so nothing is lost but the
    // interrupted epoch, and the user needs no other command than `--resume`. Without `--resume`,
    // a directory whose run never finished an epoch (a failed start: bad data, a typo in the
    // config) is trained into afresh too; only a run with checkpoints is protected.
    let resume_from = if options.resume && config_path.exists() {
        if has_checkpoint {
            checkpoint::verify_run(run_dir)?;
        }
        let stored = TrainConfig::load(&config_path, &[])?;
        if stored != config {
            return Err(run_error(
                &config_path,
                "the configuration given differs from the one this run was started with; resume without \
                 --config/--set, or start a new run with another --out",
            ));
        }
        checkpoint::existing(run_dir, checkpoint::LAST)
    } else {
        if !options.resume && has_checkpoint {
            return Err(run_error(
                run_dir,
                "already holds a trained run (checkpoints/); pass --resume to continue it or choose another --out",
            ));
        }
        None
    };
    if resume_from.is_none() {
        std::fs::create_dir_all(run_dir).map_err(|e| run_error(run_dir, e.to_string()))?;
        write_atomic(&config_path, config.to_toml().as_bytes())?;
        let lens_path = run_dir.join(checkpoint::LENS_FILE);
        match dataset.color_lens() {
            Some(lens) => lens.save(&lens_path)?,
            None if lens_path.exists() => {
                std::fs::remove_file(&lens_path).map_err(|e| run_error(&lens_path, e.to_string()))?;
            }
            None => {}
        }
    }
    let log = RunLog::new(run_dir.join(checkpoint::LOG_FILE), options.progress);
    for note in &resolution_notes(&config_before, &config) {
        log.line(note);
    }

    let cache_dir = options
        .cache_dir
        .clone()
        .unwrap_or_else(|| vidloc_cache::default_cache_dir(&dataset));
    let saved_stats = if resume_from.is_some() {
        Some(PoseStats::load(&stats_path)?)
    } else {
        None
    };
    let data = samples::prepare(&config, &dataset, &cache_dir, saved_stats)?;
    if saved_stats.is_none() {
        data.normalizer.stats.save(&stats_path)?;
        checkpoint::seal_run(run_dir)?;
    }
    log.line(&format!(
        "dataset {} ({}): training on {} ({} samples of {} frames), validating on {}; frames {}",
        dataset.name,
        dataset.root.display(),
        vidloc_data::holdout::name_list(&data.train_sequences),
        data.samples.len(),
        if config.model.kind.is_sequence() {
            lengths_text(&config.clip.training_lengths())
        } else {
            "1".to_string()
        },
        data.validation.description,
        match data.cache_status {
            CacheStatus::Built | CacheStatus::Rebuilt(_) => "decoded and cached",
            CacheStatus::Loaded => "read from the cache",
        }
    ));
    let unit = dataset.units.symbol();
    log.line(&match (dataset.units, dataset.metric_scale) {
        (_, Some(scale)) => format!("positions in metres: split.txt gives the metric scale {scale}"),
        (vidloc_data::LengthUnit::Unscaled, None) => {
            "positions in the reconstruction's own units (no metric scale: add `scale F` to split.txt)"
                .to_string()
        }
        (vidloc_data::LengthUnit::Metres, None) => "positions in metres".to_string(),
    });
    for note in &data.notes {
        if note.starts_with("warning:") {
            log.warning(note);
        } else {
            log.line(note);
        }
    }
    if let Some(warning) = &data.validation.warning {
        // On stderr even with progress off: the user must see that the test split selects.
        log.warning(warning);
    }
    if let CacheStatus::Rebuilt(reason) = &data.cache_status {
        log.warning(&format!("warning: {reason}; the frame cache was rebuilt"));
    }

    let train_device = device.clone().autodiff();
    train_device.seed(config.seed);
    let mut network = initial_network(&config, &train_device)?;
    if let Some(source) = config
        .model
        .weights
        .as_ref()
        .or(config.model.init_backbone_from.as_ref())
    {
        log.line(&format!("backbone initialised from {}", source.display()));
    }
    let mut optimizer = ModuleOptimizer::from(FusedAdam::new(1e-8));
    let mut state = CheckpointState {
        epochs_done: 0,
        best: None,
        depth_units_per_metre: dataset.depth_units_per_metre(),
    };
    let mut history = Vec::new();
    if resume_from.is_none() && metrics_path.exists() {
        // A `--resume` that starts afresh drops the epochs of the killed attempt.
        metrics::rewrite(&metrics_path, &[]).map_err(|e| run_error(&metrics_path, e.to_string()))?;
    }
    if let Some(dir) = &resume_from {
        state = checkpoint::read_state(dir)?;
        network = checkpoint::load_network(dir, network)?;
        optimizer = checkpoint::load_optimizer(dir, optimizer)?;
        history = metrics::read(&metrics_path)?;
        history.retain(|m| m.epoch <= state.epochs_done);
        metrics::rewrite(&metrics_path, &history).map_err(|e| run_error(&metrics_path, e.to_string()))?;
        log.line(&format!(
            "resuming after epoch {} from {}",
            state.epochs_done,
            dir.display()
        ));
    }

    let weights = LossWeights {
        translation: config.train.alpha_translation,
        rotation: config.train.alpha_rotation,
    };
    let frozen = if config.model.freeze_backbone {
        let started = Instant::now();
        let source = backbone_source(&config)?;
        let (cache, status, file) =
            features::training_features(&network, &data, &config, &dataset, &source, &cache_dir, device)?;
        let (mean, std) = cache.scale_summary();
        if let CacheStatus::Rebuilt(reason) = &status {
            log.warning(&format!("warning: {reason}; the feature cache was rebuilt"));
        }
        let origin = match status {
            CacheStatus::Built | CacheStatus::Rebuilt(_) => {
                format!("computed in {:.1} s", started.elapsed().as_secs_f64())
            }
            CacheStatus::Loaded => "read from the feature cache".to_string(),
        };
        log.line(&format!(
            "backbone frozen: {} views × {} frames of {} features (mean {mean:.3}, std {std:.3} per \
             dimension) {origin} ({}); training the head only",
            cache.views,
            cache.frames,
            cache.dim,
            file.display()
        ));
        Some(cache)
    } else {
        None
    };
    let steps_per_epoch = data.steps_per_epoch(config.train.batch_size);
    let epochs = config.train.planned_epochs(steps_per_epoch);
    log.line(&budget_line(&config, steps_per_epoch, epochs));
    let validate_every = epochs.div_ceil(MAX_VALIDATIONS).max(1);
    for epoch in state.epochs_done..epochs {
        let started = Instant::now();
        let seed = epoch_seed(config.seed, epoch);
        train_device.seed(seed);
        let mut order: Vec<usize> = (0..data.samples.len()).collect();
        order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        let mut augment = ChaCha8Rng::seed_from_u64(seed);
        augment.set_stream(1);

        let frames_total = data.frames_total() as u64;
        let bar = progress_bar(options.progress, frames_total, epoch + 1, epochs);
        let mut loss_sum = 0.0;
        let mut batch_order = ChaCha8Rng::seed_from_u64(seed);
        batch_order.set_stream(3);
        let batches = data.batches(&order, config.train.batch_size, &mut batch_order);
        let batch_count = batches.len();
        for (step, ids) in batches.iter().enumerate() {
            if options.stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed)) {
                bar.finish_and_clear();
                return Err(TrainError::Interrupted {
                    run: run_dir.clone(),
                    epoch: epoch + 1,
                });
            }
            let progress =
                (epoch * batch_count + step) as f64 / (epochs * batch_count).saturating_sub(1).max(1) as f64;
            let learning_rate = config.train.learning_rate * config.train.lr_schedule.factor(progress);
            let loss = if let Some(cache) = &frozen {
                let (features, targets) = cache.batch(&data, ids, &mut augment, &train_device);
                features::head_loss(&network, features, targets, weights, config.train.feature_dropout)
            } else {
                let (clips, targets) = data.batch(ids, &mut augment, &train_device)?;
                match network.forward(clips, Stochastic::On) {
                    SequenceOutput::Pose(poses) => pose_loss(poses, targets, weights),
                    SequenceOutput::Mixture(mixture) => mixture_nll(&mixture, targets),
                }
            };
            let value = loss.clone().into_scalar::<f32>() as f64;
            if !value.is_finite() {
                return Err(run_error(
                    run_dir,
                    format!("training diverged in epoch {} (loss {value})", epoch + 1),
                ));
            }
            loss_sum += value;
            let grads = GradientsParams::from_grads(loss.backward(), &network);
            network = optimizer.step(learning_rate, network, grads);
            bar.inc(ids.iter().map(|&id| data.samples[id].len()).sum::<usize>() as u64);
            bar.set_message(format!("loss {value:.4}"));
        }
        bar.finish_and_clear();
        let train_seconds = started.elapsed().as_secs_f64();

        let due = (epoch + 1) % validate_every == 0 || epoch + 1 == epochs;
        let validation = if data.validation.sequences.is_empty() || !due {
            None
        } else {
            Some(validate(
                &network,
                &data,
                &config,
                state.depth_units_per_metre,
                device,
            )?)
        };
        let metrics = EpochMetrics {
            epoch: epoch + 1,
            train_loss: loss_sum / batch_count as f64,
            val_median_translation_m: validation.map(|v| v.0),
            val_median_rotation_deg: validation.map(|v| v.1),
            seconds: started.elapsed().as_secs_f64(),
            frames_per_second: frames_total as f64 / train_seconds,
            steps: (epoch + 1) * batch_count,
        };
        let validated = match validation {
            Some((t, r)) => format!("validation median {t:.3} {unit} {r:.2}°"),
            None if data.validation.sequences.is_empty() => "no validation".to_string(),
            None => format!("validated every {validate_every} epochs"),
        };
        log.line(&format!(
            "epoch {}/{}: loss {:.5}, {validated}, {:.1} s, {:.1} frames/s",
            metrics.epoch, epochs, metrics.train_loss, metrics.seconds, metrics.frames_per_second
        ));
        metrics::append(&metrics_path, &metrics).map_err(|e| run_error(&metrics_path, e.to_string()))?;
        history.push(metrics);

        state.epochs_done = epoch + 1;
        if let Some((val_t, _)) = validation
            && config.train.checkpoint == CheckpointChoice::Best
            && state.best.is_none_or(|(best, _): (f64, usize)| val_t < best)
        {
            state.best = Some((val_t, epoch + 1));
            checkpoint::save(run_dir, checkpoint::BEST, &network, &optimizer, &state)?;
        }
        checkpoint::save(run_dir, checkpoint::LAST, &network, &optimizer, &state)?;
    }
    match state.best {
        Some((best, epoch)) => log.line(&format!(
            "done: best validation median translation {best:.3} {unit} at epoch {epoch}"
        )),
        None if config.train.checkpoint == CheckpointChoice::Last => {
            log.line("done: the last epoch is the model (train.checkpoint = \"last\")")
        }
        None => log.line("done: no validation, the last epoch is the model"),
    }
    Ok(TrainOutcome {
        epochs: history,
        cache_status: data.cache_status,
    })
}

/// `config` with what depends on the data resolved, as the run records it: `data.crop` in the
/// orientation of the first training frame ([`pipeline::oriented_crop`]).
fn resolve_for_data(mut config: TrainConfig, dataset: &Dataset) -> Result<TrainConfig, TrainError> {
    if let Some(first) = dataset.frames(vidloc_data::Split::Train).next() {
        let (width, height) = pipeline::frame_size(&config, first)?;
        config.data.crop = pipeline::oriented_crop(config.data.crop, width, height);
    }
    Ok(config)
}

/// Log lines for the values [`resolve_for_data`] changed.
fn resolution_notes(given: &TrainConfig, resolved: &TrainConfig) -> Vec<String> {
    let mut notes = Vec::new();
    if given.data.crop != resolved.data.crop {
        let ([gw, gh], [rw, rh]) = (given.data.crop, resolved.data.crop);
        notes.push(format!(
            "data.crop {gw}x{gh} turned to {rw}x{rh}, the orientation of the training frames (recorded in config.toml)"
        ));
    }
    notes
}

/// The log line saying how long the run trains and why.
fn budget_line(config: &TrainConfig, steps_per_epoch: usize, epochs: usize) -> String {
    let t = &config.train;
    let why = if epochs > t.epochs {
        format!(
            "raised from train.epochs = {} to reach train.min_steps = {}",
            t.epochs, t.min_steps
        )
    } else if epochs < t.epochs {
        format!(
            "lowered from train.epochs = {} to stay within train.max_steps = {}",
            t.epochs, t.max_steps
        )
    } else {
        "train.epochs".to_string()
    };
    format!(
        "budget: {epochs} epochs of {steps_per_epoch} steps = {} Adam steps ({why})",
        epochs * steps_per_epoch
    )
}

/// The file a frozen backbone's weights come from: `model.weights`, or the checkpoint model of
/// `model.init_backbone_from`.
fn backbone_source(config: &TrainConfig) -> Result<PathBuf, TrainError> {
    match (&config.model.weights, &config.model.init_backbone_from) {
        (Some(weights), _) => Ok(weights.clone()),
        (None, Some(run)) => checkpoint::source_model(run)
            .ok_or_else(|| run_error(run, "model.init_backbone_from: the run has no checkpoint")),
        (None, None) => Err(TrainError::Weights(
            "model.freeze_backbone needs model.weights or model.init_backbone_from".into(),
        )),
    }
}

/// A fresh network, with pretrained backbone weights when the config names them.
fn initial_network(config: &TrainConfig, device: &Device) -> Result<Network, TrainError> {
    let channels = config.data.input.channels();
    let fresh = || {
        Backbone::new(
            &BackboneConfig {
                kind: config.model.backbone_kind(),
                in_channels: channels,
            },
            device,
        )
    };
    let backbone = match (&config.model.weights, &config.model.init_backbone_from) {
        (Some(_), Some(_)) => {
            return Err(TrainError::Weights(
                "model.weights and model.init_backbone_from both name starting weights; keep one".into(),
            ));
        }
        (None, None) => return Ok(Network::new(&config.model, channels, device)),
        (Some(path), None) => {
            load_pretrained(fresh(), path).map_err(|e| TrainError::Weights(e.to_string()))?
        }
        (None, Some(run)) => backbone_of_run(config, run, device)?,
    };
    Ok(Network::from_backbone(&config.model, backbone, device))
}

/// The trained backbone of the run in `run_dir` (its best checkpoint, else its last).
fn backbone_of_run(config: &TrainConfig, run_dir: &Path, device: &Device) -> Result<Backbone, TrainError> {
    let source = TrainConfig::load(&run_dir.join(checkpoint::CONFIG_FILE), &[])?;
    if source.model.backbone_kind() != config.model.backbone_kind() || source.data.input != config.data.input
    {
        return Err(run_error(
            run_dir,
            format!(
                "model.init_backbone_from: that run's backbone is {:?} on {} input, this one is {:?} on {}",
                source.model.backbone_kind(),
                source.data.input,
                config.model.backbone_kind(),
                config.data.input
            ),
        ));
    }
    let dir = checkpoint::existing(run_dir, checkpoint::BEST)
        .or_else(|| checkpoint::existing(run_dir, checkpoint::LAST))
        .ok_or_else(|| run_error(run_dir, "model.init_backbone_from: the run has no checkpoint"))?;
    // (`checkpoint::source_model` names the model file of this same checkpoint.)
    let network = Network::new(&source.model, source.data.input.channels(), device);
    Ok(match checkpoint::load_network(&dir, network)? {
        Network::PoseNet(net) => net.backbone,
        Network::VidLoc(net) => net.backbone,
    })
}

/// Median translation (m) and rotation (°) error over the validation frames.
fn validate(
    network: &Network,
    data: &EpochData,
    config: &TrainConfig,
    depth_units_per_metre: f64,
    device: &Device,
) -> Result<(f64, f64), TrainError> {
    let model = TrainedModel::from_parts(
        network.valid(),
        data.normalizer,
        config.clone(),
        depth_units_per_metre,
        device,
    );
    let ValidationSet { store, sequences, .. } = &data.validation;
    let view = pipeline::eval_view(config);
    let mut errors = Vec::new();
    for seq in sequences {
        let source = FrameSource::Store {
            store,
            range: seq.range.clone(),
            view,
        };
        let outputs = model.run_windows(&source, model.default_window(), Stochastic::Off)?;
        for (estimate, truth) in model.average_poses(&outputs).iter().zip(&seq.poses) {
            errors.push(frame_error(estimate, truth));
        }
    }
    let summary = ErrorSummary::from_errors(&errors);
    Ok((summary.median_translation_m, summary.median_rotation_deg))
}

/// The epoch's bar ([`vidloc_data::progress`], the workspace's one progress policy).
fn progress_bar(enabled: bool, frames: u64, epoch: usize, epochs: usize) -> ProgressBar {
    if !enabled {
        return ProgressBar::hidden();
    }
    vidloc_data::progress::bar(frames, &format!("epoch {epoch}/{epochs} (frames)"))
}

/// Writes `bytes` to `path` atomically ([`vidloc_data::atomic`]).
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), TrainError> {
    vidloc_data::atomic::write_bytes(path, bytes).map_err(|e| run_error(path, e.to_string()))
}

/// `10`, or `10/20/50/100` for several clip lengths.
fn lengths_text(lengths: &[usize]) -> String {
    lengths.iter().map(usize::to_string).collect::<Vec<_>>().join("/")
}
