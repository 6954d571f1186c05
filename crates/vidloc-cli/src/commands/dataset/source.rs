//! The dataset a `vidloc dataset` subcommand reads: `--data DIR` (or DIR as the positional
//! argument) and the readers' options.

use std::path::PathBuf;

use clap::Args;
use vidloc_app::dataset::{
    DEFAULT_TOLERANCE_S, OpenOptions, PoseSource, RobotCarCamera, RobotCarOptions, camera_to_vehicle,
};

#[derive(Args)]
pub(super) struct DataArgs {
    /// Dataset root: a 7-Scenes/synthetic scene, a Cambridge scene, a TUM RGB-D sequence (or a
    /// directory of them), a RobotCar traversal (or a directory of them), a COLMAP project
    /// (sparse/0/*.txt + images/), or a directory with transforms.json; own data takes its
    /// splits from split.txt.
    #[arg(long = "data", value_name = "DIR", required_unless_present = "dir")]
    data: Option<PathBuf>,
    /// The dataset root, as --data.
    #[arg(value_name = "DIR", conflicts_with = "data")]
    dir: Option<PathBuf>,
    /// TUM RGB-D only: largest time difference, seconds, for associating colour with depth and
    /// ground truth.
    #[arg(long, default_value_t = DEFAULT_TOLERANCE_S)]
    tum_tolerance: f64,
    /// RobotCar only: camera (stereo_centre, stereo_left, stereo_right, mono_left, mono_right,
    /// mono_rear).
    #[arg(long, default_value = "stereo_centre")]
    robotcar_camera: RobotCarCamera,
    /// RobotCar only: pose source, `ins` (gps/ins.csv) or `vo` (vo/vo.csv chained).
    #[arg(long, default_value = "ins")]
    robotcar_poses: PoseSource,
    /// RobotCar only: camera pose in the vehicle frame, the SDK's x,y,z,roll,pitch,yaw (metres,
    /// radians; default identity).
    #[arg(long, value_parser = numbers::<6>, value_name = "X,Y,Z,ROLL,PITCH,YAW")]
    robotcar_extrinsics: Option<[f64; 6]>,
    /// RobotCar only: local origin northing,easting,down (default: the first INS line).
    #[arg(long, value_parser = numbers::<3>, value_name = "NORTH,EAST,DOWN")]
    robotcar_origin: Option<[f64; 3]>,
    /// RobotCar only: keep every n-th image.
    #[arg(long, default_value_t = 1)]
    robotcar_every_nth: usize,
    /// RobotCar only: drop images closer than this many metres to the last kept one.
    #[arg(long, default_value_t = 0.0)]
    robotcar_min_distance: f64,
}

impl DataArgs {
    /// The dataset root (clap requires one of the two spellings).
    pub(super) fn dir(&self) -> PathBuf {
        self.data.clone().or_else(|| self.dir.clone()).unwrap_or_default()
    }

    pub(super) fn options(&self) -> anyhow::Result<OpenOptions> {
        if !(self.tum_tolerance.is_finite() && self.tum_tolerance >= 0.0) {
            anyhow::bail!("--tum-tolerance must be a non-negative number of seconds");
        }
        let robotcar = RobotCarOptions {
            camera: self.robotcar_camera,
            poses: self.robotcar_poses,
            origin: self.robotcar_origin,
            camera_to_vehicle: camera_to_vehicle(self.robotcar_extrinsics),
            every_nth: self.robotcar_every_nth,
            min_distance_m: self.robotcar_min_distance,
        };
        Ok(OpenOptions {
            tum_tolerance_s: self.tum_tolerance,
            robotcar,
        })
    }
}

/// `N` comma-separated numbers, e.g. `1.5,0,-2`.
fn numbers<const N: usize>(text: &str) -> anyhow::Result<[f64; N]> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("{text:?}: expected {N} comma-separated numbers"))?;
    values
        .try_into()
        .map_err(|v: Vec<f64>| anyhow::anyhow!("{text:?}: expected {N} numbers, got {}", v.len()))
}
