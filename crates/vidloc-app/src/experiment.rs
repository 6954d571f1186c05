//! `vidloc experiment` as one call per experiment.

use std::path::Path;

use vidloc_eval::plots::PlotStyle;
use vidloc_eval::protocol::{WindowStudy, window_length_study};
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
        out,
        &PlotStyle::detect(),
    )?)
}
