//! What the demo prints when it is done.

use std::fmt;
use std::path::PathBuf;

use vidloc_eval::protocol::WindowStudy;
use vidloc_eval::trajectories::TrajectoryStudy;
use vidloc_eval::uncertainty::{Calibration, calibration_markdown};
use vidloc_eval::window::window_markdown;

/// The demo's results, as printed on stdout (the full story is in `report`).
#[derive(Debug, Clone)]
pub struct DemoSummary {
    /// Table 1 over the scenes (Markdown).
    pub table: String,
    /// Window-length studies, by scene.
    pub studies: Vec<(String, WindowStudy)>,
    /// The outdoor trajectory studies (VidLoc per window length), by scene.
    pub trajectories: Vec<(String, TrajectoryStudy)>,
    /// Calibrations of the mixture output, labelled.
    pub calibrations: Vec<(String, Calibration)>,
    /// The paper's claims, one sentence each.
    pub claims: Vec<String>,
    /// `report.md`.
    pub report: PathBuf,
    /// Wall-clock seconds of the whole demo.
    pub seconds: f64,
}

impl fmt::Display for DemoSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}", self.table)?;
        for (scene, study) in &self.studies {
            writeln!(
                f,
                "Window length study ({scene} scene, VidLoc):\n{}",
                window_markdown(&study.rows)
            )?;
            for n in &study.notes {
                writeln!(f, "note: {n}")?;
            }
        }
        for (scene, study) in &self.trajectories {
            writeln!(
                f,
                "Trajectories ({scene} scene, VidLoc per window length; figures in {scene}/trajectories/):\n{}",
                window_markdown(&study.rows)
            )?;
        }
        for (scene, c) in &self.calibrations {
            writeln!(
                f,
                "Uncertainty calibration ({scene}):\n{}",
                calibration_markdown(c)
            )?;
        }
        for c in &self.claims {
            writeln!(f, "- {c}")?;
        }
        writeln!(f, "report: {} ({:.0} s)", self.report.display(), self.seconds)
    }
}
