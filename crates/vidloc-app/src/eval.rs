//! `vidloc eval` as one call: evaluate trained runs (and other methods' pose logs) on a
//! dataset's test split and write every artefact of `vidloc-eval`'s protocol.

use std::path::PathBuf;

use vidloc_data::Dataset;
use vidloc_eval::Report;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{EvalOptions, evaluate_scene, read_pose_logs, write_all};
use vidloc_nn::Device;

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
}

/// Open a dataset, naming its root in the error.
pub fn open_dataset(path: &std::path::Path) -> Result<Dataset, AppError> {
    Dataset::open(path).map_err(|source| AppError::Dataset {
        path: path.to_path_buf(),
        source,
    })
}

/// Evaluate and write `out/{metrics.json, table.md, report.md, <scene>/…}`; returns the table.
pub fn evaluate(request: &EvalRequest, device: &Device) -> Result<String, AppError> {
    let dataset = open_dataset(&request.data)?;
    let runs = request
        .runs
        .iter()
        .map(|r| LoadedRun::load(r, device))
        .collect::<Result<Vec<_>, _>>()?;
    let extra = request
        .poses
        .iter()
        .map(|(name, dir)| read_pose_logs(name, dir, &dataset))
        .collect::<Result<Vec<_>, _>>()?;
    let scene = evaluate_scene(&dataset, &runs, extra, &request.options)?;
    let mut report = Report::new(&format!("Evaluation of {}", dataset.name));
    let (_, table) = write_all(&request.out, &[scene], &mut report, &PlotStyle::detect())?;
    report.write(&request.out.join("report.md"))?;
    Ok(table)
}
