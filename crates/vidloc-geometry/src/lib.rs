//! Rigid camera poses and the error metrics of camera relocalization.
//!
//! Conventions, stated once for the whole workspace:
//!
//! * **Quaternions** are Hamilton unit quaternions. The storage order is never implicit: build one
//!   with [`Quat::from_wxyz`] (7-Scenes, PoseNet, Cambridge: `w x y z`) or [`Quat::from_xyzw`]
//!   (TUM RGB-D, ROS: `x y z w`) and read it back with [`Quat::to_wxyz`] / [`Quat::to_xyzw`].
//! * **Double cover.** `q` and `−q` are the same rotation. [`Quat::canonical`] picks the
//!   hemisphere `w ≥ 0`; every network target and every written pose uses it.
//! * **Rotation error** between two orientations is the angle of the relative rotation,
//!   `2·acos(|⟨q1, q2⟩|)`: the absolute value makes it blind to the sign of either quaternion, and
//!   it is evaluated in a form that stays accurate near 0° and never yields NaN. See
//!   [`rotation_error_deg`].
//! * **Poses** map points: `p' = R·p + t`. A [`CamToWorld`] pose maps camera coordinates to world
//!   coordinates (the 7-Scenes `pose.txt` convention: its translation is the camera centre in the
//!   world); a [`WorldToCam`] pose is its inverse (the extrinsics of a projection). The two are
//!   distinct types so that one is never used as the other.
//! * **Camera axes** follow 7-Scenes/OpenCV: x right, y down, z forward.
#![cfg_attr(not(test), deny(clippy::unwrap_used))]

mod error;
pub mod euler;
pub mod lens;
mod matrix;
mod mean;
mod metrics;
mod pose;
mod quat;

pub use error::GeometryError;
pub use lens::Distortion;
pub use matrix::Mat4;
pub use mean::{mean_quaternion, mean_translation};
pub use metrics::{
    ErrorSummary, FrameError, frame_error, median, pct_within, rotation_error_deg, translation_error,
};
pub use pose::{CamToWorld, Pose, WorldToCam};
pub use quat::Quat;

/// A 3-vector in metres (or unitless, for directions).
pub type Vec3 = [f64; 3];
