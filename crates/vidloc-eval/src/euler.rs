//! Roll, pitch and yaw of an orientation, for plotting the six pose coordinates against time
//! (the paper's RobotCar figure). Convention: `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (aerospace
//! Z-Y-X), angles in degrees.

use vidloc_geometry::Quat;

/// `[roll, pitch, yaw]` in degrees, roll and yaw in (−180, 180], pitch in [−90, 90].
pub fn roll_pitch_yaw_deg(q: Quat) -> [f64; 3] {
    let r = q.to_matrix();
    let roll = r[2][1].atan2(r[2][2]);
    let pitch = (-r[2][0]).clamp(-1.0, 1.0).asin();
    let yaw = r[1][0].atan2(r[0][0]);
    [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()]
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
