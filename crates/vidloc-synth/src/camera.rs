//! The pinhole camera: 7-Scenes intrinsics scaled to the output size, and camera orientations
//! built from yaw, pitch and roll in the scenes' z-up world.
//!
//! Pixel `(u, v)` (integer column and row) looks along `R · ((u − cx)/fx, (v − cy)/fy, 1)` in the
//! 7-Scenes camera axes (x right, y down, z forward). The principal point is the image centre,
//! `((w − 1)/2, (h − 1)/2)` in these integer-centred pixel coordinates, so back-projecting a depth
//! pixel with the recorded intrinsics lands exactly where it was rendered from.

use serde::{Deserialize, Serialize};
use vidloc_data::Intrinsics;
use vidloc_geometry::{CamToWorld, Pose, Quat, Vec3};

use crate::SynthError;

/// 7-Scenes focal length (pixels) at 640 pixels width.
const SEVEN_SCENES_FOCAL: f64 = 585.0;
/// 7-Scenes image width the focal length refers to.
const SEVEN_SCENES_WIDTH: f64 = 640.0;

/// The renderer's pinhole camera: `vidloc_data::Intrinsics` (read through `Deref`: `camera.fx`,
/// …), which is also what `scene.json` records and the data reader reads back.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Camera(pub Intrinsics);

impl std::ops::Deref for Camera {
    type Target = Intrinsics;

    fn deref(&self) -> &Intrinsics {
        &self.0
    }
}

impl Camera {
    /// The 7-Scenes camera scaled to `width × height`: `fx = fy = 585·width/640`, principal point at
    /// the image centre. Square pixels whatever the aspect ratio.
    pub fn seven_scenes(width: u32, height: u32) -> Result<Camera, SynthError> {
        if !(8..=4096).contains(&width) || !(8..=4096).contains(&height) {
            return Err(SynthError::Options(format!(
                "image size {width}×{height} is outside 8…4096 pixels per side"
            )));
        }
        let f = SEVEN_SCENES_FOCAL * width as f64 / SEVEN_SCENES_WIDTH;
        Ok(Camera(Intrinsics {
            fx: f,
            fy: f,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            width,
            height,
        }))
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// Camera-space direction `((u − cx)/fx, (v − cy)/fy, 1)` through pixel `(u, v)`.
    #[inline]
    pub fn pixel_direction(&self, u: f64, v: f64) -> [f64; 3] {
        [(u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0]
    }
}

/// The camera-to-world pose of a camera at `position` (z-up world) whose optical axis has heading
/// `yaw` (radians, counter-clockwise from +x) and elevation `pitch` (positive looks up), rolled by
/// `roll` about the optical axis (positive tips the camera's x axis towards world down).
pub fn camera_pose(position: Vec3, yaw: f64, pitch: f64, roll: f64) -> CamToWorld {
    let (sy, cy) = yaw.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let forward = [cp * cy, cp * sy, sp];
    // Right is horizontal before roll; down completes the right-handed frame (right × down = forward).
    let right0 = [sy, -cy, 0.0];
    let down0 = cross(forward, right0);
    let (sr, cr) = roll.sin_cos();
    let right: Vec3 = std::array::from_fn(|i| cr * right0[i] + sr * down0[i]);
    let down: Vec3 = std::array::from_fn(|i| -sr * right0[i] + cr * down0[i]);
    let m = [
        [right[0], down[0], forward[0]],
        [right[1], down[1], forward[1]],
        [right[2], down[2], forward[2]],
    ];
    let q = Quat::from_rotation_matrix(m).expect("an orthonormal frame is a rotation");
    CamToWorld(Pose::new(q.canonical(), position))
}

fn cross(a: Vec3, b: Vec3) -> Vec3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intrinsics_scale_with_width() {
        let c = Camera::seven_scenes(160, 120).unwrap();
        assert_eq!((c.fx, c.fy, c.cx, c.cy), (146.25, 146.25, 79.5, 59.5));
        assert!(Camera::seven_scenes(4, 120).is_err());
    }

    #[test]
    fn pose_axes_follow_seven_scenes() {
        // Facing +y, level: camera z → world +y, camera x (right) → world +x, camera y (down) → −z.
        let p = camera_pose([1.0, 2.0, 1.5], std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let r = p.orientation();
        let close = |a: Vec3, b: Vec3| (0..3).all(|i| (a[i] - b[i]).abs() < 1e-12);
        assert!(close(r.rotate([0.0, 0.0, 1.0]), [0.0, 1.0, 0.0]));
        assert!(close(r.rotate([1.0, 0.0, 0.0]), [1.0, 0.0, 0.0]));
        assert!(close(r.rotate([0.0, 1.0, 0.0]), [0.0, 0.0, -1.0]));
        assert_eq!(p.position(), [1.0, 2.0, 1.5]);
        // Pitch up by 30°: the optical axis rises.
        let up = camera_pose([0.0; 3], 0.0, 30f64.to_radians(), 0.0)
            .orientation()
            .rotate([0.0, 0.0, 1.0]);
        assert!((up[2] - 0.5).abs() < 1e-12 && up[0] > 0.8);
    }
}
