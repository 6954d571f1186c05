//! Z-Y-X Euler angles, the one convention vidloc uses (the RobotCar SDK's and the aerospace one):
//! `R = Rz(yaw) · Ry(pitch) · Rx(roll)`, roll about x first, then pitch about y, then yaw about z,
//! all about the fixed axes; radians.

use crate::Quat;

/// The rotation `Rz(yaw) · Ry(pitch) · Rx(roll)` (radians).
pub fn euler_to_quat(roll: f64, pitch: f64, yaw: f64) -> Quat {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let m = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ];
    // A product of three rotation matrices is a rotation matrix (orthonormal, det +1).
    Quat::from_rotation_matrix(m).expect("a product of rotations is a rotation")
}

/// `[roll, pitch, yaw]` of a rotation (radians): the inverse of [`euler_to_quat`] with roll and
/// yaw in `(−π, π]` and pitch in `[−π/2, π/2]` (the RobotCar SDK's `so3_to_euler`, first
/// solution).
pub fn quat_to_euler(q: Quat) -> [f64; 3] {
    let m = q.to_matrix();
    let roll = m[2][1].atan2(m[2][2]);
    let yaw = m[1][0].atan2(m[0][0]);
    let pitch = (-m[2][0]).atan2((m[0][0] * m[0][0] + m[1][0] * m[1][0]).sqrt());
    [roll, pitch, yaw]
}
