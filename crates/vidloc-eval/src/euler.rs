//! Roll, pitch and yaw of an orientation in degrees, for plotting the six pose coordinates
//! against time (the paper's RobotCar figure), in [`vidloc_geometry::euler`]'s Z-Y-X convention.

use vidloc_geometry::Quat;
use vidloc_geometry::euler::quat_to_euler;

/// `[roll, pitch, yaw]` in degrees, roll and yaw in (−180, 180], pitch in [−90, 90].
pub fn roll_pitch_yaw_deg(q: Quat) -> [f64; 3] {
    quat_to_euler(q).map(f64::to_degrees)
}

/// Remove 360° jumps from a series of angles (degrees), so a curve crossing ±180° stays continuous.
pub fn unwrap_deg(angles: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(angles.len());
    let mut offset: f64 = 0.0;
    for (i, &a) in angles.iter().enumerate() {
        if i > 0 {
            let d: f64 = a + offset - out[i - 1];
            if d > 180.0 {
                offset -= 360.0 * ((d + 180.0) / 360.0f64).floor();
            } else if d < -180.0 {
                offset += 360.0 * ((-d + 180.0) / 360.0f64).floor();
            }
        }
        out.push(a + offset);
    }
    out
}
