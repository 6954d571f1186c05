//! `vidloc dataset`: the dataset readers' options and the dataset commands (check, summary,
//! loader benchmark, cache inventory, pose statistics, export), reached by the binary through this
//! crate only.

pub use vidloc_data::image::InputMode;
mod cache;
mod loadbench;

pub use cache::{CacheCleanup, cache_report, default_cache_dir};

pub use loadbench::{LoadBenchRequest, bench_dataset};
pub use vidloc_data::robotcar::{PoseSource, RobotCarCamera, RobotCarOptions};
pub use vidloc_data::summary::{check, summarize};
pub use vidloc_data::tum::DEFAULT_TOLERANCE_S;
pub use vidloc_data::tum_export::export_tum;
pub use vidloc_data::{Dataset, OpenOptions, PoseStats, Split};

use vidloc_geometry::Pose;

/// The camera pose in the vehicle frame from the RobotCar SDK's `x, y, z, roll, pitch, yaw`
/// (metres, radians); `None` is the identity.
pub fn camera_to_vehicle(xyzrpy: Option<[f64; 6]>) -> Pose {
    xyzrpy.map_or(Pose::IDENTITY, vidloc_data::robotcar::euler::se3_from_xyzrpy)
}
