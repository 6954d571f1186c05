//! The RobotCar SDK's pose parameterisation: `x, y, z, roll, pitch, yaw` with
//! `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (`transform.euler_to_so3`, `build_se3_transform`), angles
//! in radians. The same six numbers describe INS poses (`northing, easting, down` and the
//! vehicle attitude), VO relative motions and the SDK's extrinsics files.

use vidloc_geometry::{Pose, Quat};

/// The rotation `Rz(yaw) · Ry(pitch) · Rx(roll)` (radians): roll about x first, then pitch about
/// y, then yaw about z, all about the fixed axes.
pub fn euler_to_quat(roll: f64, pitch: f64, yaw: f64) -> Quat {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    let m = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ];
    Quat::from_rotation_matrix(m).expect("a product of rotations is a rotation")
}

/// `(roll, pitch, yaw)` of a rotation (radians), the inverse of [`euler_to_quat`] with pitch in
/// `[−π/2, π/2]` (the SDK's `so3_to_euler`, first solution).
pub fn quat_to_euler(q: Quat) -> [f64; 3] {
    let m = q.to_matrix();
    let roll = m[2][1].atan2(m[2][2]);
    let yaw = m[1][0].atan2(m[0][0]);
    let pitch = (-m[2][0]).atan2((m[0][0] * m[0][0] + m[1][0] * m[1][0]).sqrt());
    [roll, pitch, yaw]
}

/// The rigid transform of the SDK's `build_se3_transform([x, y, z, roll, pitch, yaw])`.
pub fn se3_from_xyzrpy(v: [f64; 6]) -> Pose {
    Pose::new(euler_to_quat(v[3], v[4], v[5]), [v[0], v[1], v[2]])
}

/// `[x, y, z, roll, pitch, yaw]` of a rigid transform (the SDK's `se3_to_components`).
pub fn xyzrpy_from_se3(p: &Pose) -> [f64; 6] {
    let [r, pi, y] = quat_to_euler(p.rotation);
    let t = p.translation;
    [t[0], t[1], t[2], r, pi, y]
}
