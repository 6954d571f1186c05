//! The paper's evaluation protocol for one scene, over trained runs seen only through the
//! [`TrainedRun`] trait (the networks live in `vidloc-nn`; `vidloc-app` implements the trait for
//! them, tests implement it for toy models):
//!
//! * which methods each run yields ([`evaluate_scene`]): a PoseNet run gives **PoseNet**,
//!   **Bayesian PoseNet** (MC dropout) and the **Smoothing baseline** (λ chosen on the run's
//!   held-out training frames); a VidLoc run gives **VidLoc**; a mixture-density run gives
//!   **VidLoc (mixture)** and its calibration, with a σ scale fitted on held-out training frames;
//! * Table 1's names and column order ([`names`]);
//! * the choice of VidLoc's evaluation window on held-out training frames ([`choose_window`]);
//! * other methods' TUM pose logs joining the table ([`read_pose_logs`]);
//! * every artefact of a scene and of a set of scenes ([`write_scene`], [`write_all`]);
//! * the window-length study with its files ([`window_length_study`]);
//! * the paper's claims checked on the numbers ([`claims`]).
//!
//! Model selection never looks at the test split.

mod claims;
pub mod names;
mod run;
mod scene;
mod select;
mod study;
mod write;

pub use claims::{claims, split_by_aliasing, trajectory_claims};
pub use run::{RunKind, TrainedRun};
pub use scene::{
    EvalOptions, MEAN_POSE, SceneEvaluation, SmoothingChoice, evaluate_scene, mean_pose_baseline,
    read_pose_logs,
};
pub use select::{WindowChoice, choose_window};
pub use study::{WINDOW_CSV, WINDOW_MD, WINDOW_PNG, WindowStudy, posenet_reference, window_length_study};
pub use write::{write_all, write_scene};
