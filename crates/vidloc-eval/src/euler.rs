//! Roll, pitch and yaw of an orientation in degrees, for plotting the six pose coordinates
//! against time (the paper's RobotCar figure), in [`vidloc_geometry::euler`]'s Z-Y-X convention.

use vidloc_geometry::Quat;
use vidloc_geometry::euler::quat_to_euler;

/// `[roll, pitch, yaw]` in degrees, roll and yaw in (−180, 180], pitch in [−90, 90].
pub fn roll_pitch_yaw_deg(q: Quat) -> [f64; 3] {
    quat_to_euler(q).map(f64::to_degrees)
}
