//! `vidloc.train`, `vidloc.evaluate`, `vidloc.demo`: vidloc-app's one call per command.
//!
//! Training runs on a worker thread while the calling thread waits with the GIL released, waking
//! every 100 ms to pass new epochs (read back from the run's `metrics.jsonl`, the record the run
//! keeps anyway) to the progress callback and to poll for signals: Ctrl-C raises
//! `KeyboardInterrupt` after the worker stopped before its next Adam step
//! ([`TrainOptions::stop`]), the finished epochs' checkpoints kept. Evaluation and the demo have
//! no stop point in the library: they run with the GIL released and a Ctrl-C takes effect when
//! they return.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vidloc_app::demo::{DemoRequest, PlanFile, run_demo};
use vidloc_app::eval::{EvalRequest, evaluate as app_evaluate};
use vidloc_eval::protocol::EvalOptions;
use vidloc_nn::config::TrainConfig;
use vidloc_nn::device::{DeviceChoice, select_device};
use vidloc_nn::train::{EpochMetrics, TrainOptions, checkpoint, metrics};

use crate::py::errors::{IntoPy, VidlocError, must_exist, to_py};

/// How often the waiting thread looks for new epochs and signals.
const POLL: Duration = Duration::from_millis(100);

fn cpu() -> PyResult<vidloc_nn::Device> {
    Ok(select_device(DeviceChoice::Cpu).py_err()?.device)
}

fn epoch_dict<'py>(py: Python<'py>, m: &EpochMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = py_dict!(
        py,
        "epoch" => m.epoch,
        "train_loss" => m.train_loss,
        "val_median_translation_m" => m.val_median_translation_m,
        "val_median_rotation_deg" => m.val_median_rotation_deg,
        "seconds" => m.seconds,
        "frames_per_second" => m.frames_per_second,
        "steps" => m.steps,
    );
    Ok(d)
}

/// Trains ``config`` (a TOML file) into the run directory ``out``; ``overrides`` are
/// ``KEY=VALUE`` strings as ``vidloc train --set`` takes them (``data.path`` set from ``data``
/// when given). ``progress(epoch_metrics)`` is called after every epoch. Returns every epoch's
/// metrics. Ctrl-C stops before the next step (``KeyboardInterrupt``), checkpoints kept.
#[pyfunction]
#[pyo3(signature = (config, out, overrides, progress = None, resume = false, cache = None))]
pub fn train<'py>(
    py: Python<'py>,
    config: PathBuf,
    out: PathBuf,
    overrides: Vec<String>,
    progress: Option<Bound<'py, PyAny>>,
    resume: bool,
    cache: Option<PathBuf>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    must_exist(&config, "configuration")?;
    let config = TrainConfig::load_for_training(&config, &overrides).py_err()?;
    let device = cpu()?;
    let stop = Arc::new(AtomicBool::new(false));
    let options = TrainOptions {
        run_dir: out.clone(),
        resume,
        progress: false,
        cache_dir: cache,
        stop: Some(Arc::clone(&stop)),
    };
    let worker = std::thread::Builder::new()
        .name("vidloc-train".into())
        .spawn(move || vidloc_app::train::train_run(config, &options, &device))
        .map_err(|e| to_py(&e))?;
    let metrics_path = out.join(checkpoint::METRICS_FILE);
    let mut reported = 0;
    // Epochs already in the file (a resumed run's) are not news.
    if resume {
        reported = metrics::read(&metrics_path).map(|m| m.len()).unwrap_or(0);
    }
    // Signals and the callback's exceptions (a KeyboardInterrupt raised inside it, say) both
    // stop the worker before its next step; the error is raised once it has stopped.
    let mut failed: Option<PyErr> = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(POLL));
        if failed.is_some() {
            continue;
        }
        let step = py.check_signals().and_then(|()| {
            let Some(callback) = &progress else { return Ok(()) };
            // A half-written last line is read on the next poll.
            let epochs = metrics::read(&metrics_path).unwrap_or_default();
            for m in epochs.iter().skip(reported) {
                reported += 1;
                callback.call1((epoch_dict(py, m)?,))?;
            }
            Ok(())
        });
        if let Err(e) = step {
            stop.store(true, Ordering::Relaxed);
            failed = Some(e);
        }
    }
    let result = py.detach(|| worker.join());
    if let Some(e) = failed {
        return Err(e);
    }
    let outcome = match result {
        Ok(outcome) => outcome.py_err()?,
        Err(_) => {
            return Err(VidlocError::new_err(format!(
                "{}: the training thread panicked",
                out.display()
            )));
        }
    };
    if let Some(callback) = &progress {
        for m in outcome.epochs.iter().skip(reported) {
            callback.call1((epoch_dict(py, m)?,))?;
        }
    }
    outcome.epochs.iter().map(|m| epoch_dict(py, m)).collect()
}

/// Evaluates trained ``runs`` on the test split of ``data`` and writes ``vidloc eval``'s
/// artefacts into ``out``; returns the results table (Markdown).
#[pyfunction]
#[pyo3(signature = (runs, data, out, mc_samples = 20, window = None, seed = 0, mean_pose = false))]
// The arguments are Python's keyword arguments, one per `vidloc eval` flag.
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    runs: Vec<PathBuf>,
    data: PathBuf,
    out: PathBuf,
    mc_samples: usize,
    window: Option<usize>,
    seed: u64,
    mean_pose: bool,
) -> PyResult<String> {
    must_exist(&data, "dataset")?;
    for run in &runs {
        must_exist(run, "trained run")?;
    }
    let request = EvalRequest {
        runs,
        data,
        out,
        poses: Vec::new(),
        options: EvalOptions {
            mc_samples,
            window,
            seed,
        },
        window_candidates: Vec::new(),
        mean_pose,
    };
    let device = cpu()?;
    py.detach(|| app_evaluate(&request, &device)).py_err()
}

/// Runs ``vidloc demo`` into ``out`` (``quick``: the built-in quick plan, minutes instead of
/// hours); returns the summary it prints.
#[pyfunction]
#[pyo3(signature = (out, quick = true, seed = 0, scenes = vec!["room".to_string(), "aliased".to_string()]))]
pub fn demo(py: Python<'_>, out: PathBuf, quick: bool, seed: u64, scenes: Vec<String>) -> PyResult<String> {
    let scenes = scenes
        .iter()
        .map(|s| s.parse::<vidloc_synth::SceneChoice>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| PyValueError::new_err(format!("scenes: {e}")))?;
    let request = DemoRequest {
        out,
        plan: PlanFile::builtin(quick).py_err()?,
        quick,
        seed,
        scenes,
    };
    let device = cpu()?;
    py.detach(|| run_demo(&request, &device).map(|s| s.to_string()))
        .py_err()
}
