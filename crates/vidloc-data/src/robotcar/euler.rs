//! The RobotCar SDK's pose parameterisation: `x, y, z, roll, pitch, yaw` with
//! `R = Rz(yaw) · Ry(pitch) · Rx(roll)` (`transform.euler_to_so3`, `build_se3_transform`), angles
//! in radians. The same six numbers describe INS poses (`northing, easting, down` and the
//! vehicle attitude), VO relative motions and the SDK's extrinsics files. The angles are
//! [`vidloc_geometry::euler`]'s.

use vidloc_geometry::Pose;
pub use vidloc_geometry::euler::{euler_to_quat, quat_to_euler};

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
