//! `vidloc experiment` as one call per experiment.

use std::path::Path;

use vidloc_data::progress::bar;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{TrainedRun, WindowStudy, window_length_study};
pub use vidloc_eval::trajectories::TrajectorySpec;
pub use vidloc_eval::window::window_markdown;

use vidloc_eval::trajectories::{TrajectoryStudy, trajectory_study};
use vidloc_nn::Device;

use crate::eval::open_dataset;
use crate::{AppError, LoadedRun};

/// The window-length study of the VidLoc run in `run_dir` on the test split of `data`, written
/// into `out` (`window_length.{csv,md,png}`).
pub fn window_length(
    run_dir: &Path,
    data: &Path,
    lengths: &[usize],
    out: &Path,
    device: &Device,
) -> Result<WindowStudy, AppError> {
    let dataset = open_dataset(data)?;
    let run = LoadedRun::load(run_dir, device)?;
    Ok(window_length_study(
        &run,
        &dataset,
        lengths,
        None,
        out,
        &PlotStyle::detect(),
    )?)
}

/// The paper's RobotCar figures for the VidLoc run in `run_dir` on the test split of `data`:
/// trajectories at each of `spec`'s lengths over the ground truth, the error CDF and histogram
/// at `spec.distribution_at`, and the CSV behind every figure, written into `out`.
pub fn trajectories(
    run_dir: &Path,
    data: &Path,
    spec: &TrajectorySpec,
    out: &Path,
    device: &Device,
) -> Result<TrajectoryStudy, AppError> {
    let dataset = open_dataset(data)?;
    let run = LoadedRun::load(run_dir, device)?;
    let pb = bar(spec.lengths.len() as u64, "window lengths");
    let study = trajectory_study(
        run.kind().method_name(),
        &run,
        &dataset,
        spec,
        out,
        &PlotStyle::detect(),
        |t| {
            pb.set_message(format!("window length T={t}"));
            pb.inc(1);
        },
    )?;
    pb.finish_and_clear();
    Ok(study)
}
