//! `vidloc eval` as one call: evaluate trained runs (and other methods' pose logs) on a
//! dataset's test split and write every artefact of `vidloc-eval`'s protocol.

use std::path::PathBuf;

pub use vidloc_eval::protocol::EvalOptions;

use vidloc_data::Dataset;
use vidloc_eval::Report;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{choose_window, evaluate_scene, mean_pose_baseline, read_pose_logs, write_all};
use vidloc_nn::Device;
use vidloc_nn::config::ModelKind;

use crate::{AppError, LoadedRun};

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalRequest {
    /// Run directories written by `vidloc train`.
    pub runs: Vec<PathBuf>,
    /// Dataset root; its test split is evaluated.
    pub data: PathBuf,
    /// Output directory.
    pub out: PathBuf,
    /// Other methods' TUM pose logs: (name, directory with `<sequence>.txt`).
    pub poses: Vec<(String, PathBuf)>,
    /// How the derived methods are computed.
    pub options: EvalOptions,
    /// When not empty, VidLoc's window is chosen among these lengths on the VidLoc run's
    /// held-out validation frames (as `vidloc demo` does; never on the test split), overriding
    /// `options.window`.
    pub window_candidates: Vec<usize>,
    /// Add the mean training pose as a method (the trivial baseline).
    pub mean_pose: bool,
}

/// The window lengths `vidloc eval --window auto` chooses among (the demo's candidates).
pub const AUTO_WINDOWS: [usize; 5] = [10, 20, 50, 100, 200];

/// Open a dataset, naming its root in the error.
pub fn open_dataset(path: &std::path::Path) -> Result<Dataset, AppError> {
    let dataset = Dataset::open(path).map_err(|source| AppError::Dataset {
        path: path.to_path_buf(),
        source,
    })?;
    crate::progress::detail(format_args!(
        "dataset {}: {} training and {} test frames",
        path.display(),
        dataset.frame_count(vidloc_data::Split::Train),
        dataset.frame_count(vidloc_data::Split::Test)
    ));
    Ok(dataset)
}

/// Evaluate and write `out/{metrics.json, table.md, report.md, <scene>/…}`; returns the table
/// (preceded by the window choice when `window_candidates` asked for one).
pub fn evaluate(request: &EvalRequest, device: &Device) -> Result<String, AppError> {
    let dataset = open_dataset(&request.data)?;
    let runs = request
        .runs
        .iter()
        .map(|r| LoadedRun::load(r, device))
        .collect::<Result<Vec<_>, _>>()?;
    let mut extra = Vec::new();
    if request.mean_pose {
        extra.push(mean_pose_baseline(&dataset)?);
    }
    for (name, dir) in &request.poses {
        extra.push(read_pose_logs(name, dir, &dataset)?);
    }
    let mut options = request.options;
    let mut window_note = None;
    if !request.window_candidates.is_empty()
        && let Some(vidloc) = runs.iter().find(|r| r.model_kind() == ModelKind::VidLoc)
    {
        let choice = choose_window(vidloc, &dataset, &request.window_candidates)?;
        window_note = Some(format!("VidLoc window: {}", choice.note()));
        options.window = Some(choice.window);
    }
    let scene = evaluate_scene(&dataset, &runs, extra, &options)?;
    let mut report = Report::new(&format!("Evaluation of {}", dataset.name));
    if let Some(note) = &window_note {
        report.paragraph(note);
    }
    let (_, table) = write_all(&request.out, &[scene], &mut report, &PlotStyle::detect())?;
    report.write(&request.out.join("report.md"))?;
    Ok(match window_note {
        Some(note) => format!("{note}\n\n{table}"),
        None => table,
    })
}
