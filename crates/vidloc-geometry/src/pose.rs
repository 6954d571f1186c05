//! Rigid poses and the camera-to-world / world-to-camera newtypes.

use crate::matrix::{ORTHONORMAL_TOLERANCE, validate_rigid};
use crate::{GeometryError, Mat4, Quat, Vec3};

/// A rigid transform `p ↦ R·p + t` with `R` given by a unit quaternion.
///
/// On its own a `Pose` says nothing about which frames it maps between; wrap it in
/// [`CamToWorld`] or [`WorldToCam`] whenever it is a camera pose.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// Rotation part.
    pub rotation: Quat,
    /// Translation part, metres.
    pub translation: Vec3,
}

impl Pose {
    /// The identity transform.
    pub const IDENTITY: Pose = Pose {
        rotation: Quat::IDENTITY,
        translation: [0.0; 3],
    };

    /// From rotation and translation.
    pub fn new(rotation: Quat, translation: Vec3) -> Pose {
        Pose {
            rotation,
            translation,
        }
    }

    /// From a homogeneous matrix, validated with the default tolerance (see
    /// [`Pose::from_matrix4_tol`]).
    pub fn from_matrix4(m: &Mat4) -> Result<Pose, GeometryError> {
        Pose::from_matrix4_tol(m, ORTHONORMAL_TOLERANCE)
    }

    /// From a homogeneous matrix: rejects non-finite entries, a rotation block that is not
    /// orthonormal within `tol` (`max |RᵀR − I|`), a reflection (det < 0), and a last row other
    /// than `0 0 0 1`. The rotation is stored canonical (`w ≥ 0`).
    pub fn from_matrix4_tol(m: &Mat4, tol: f64) -> Result<Pose, GeometryError> {
        validate_rigid(m, tol)?;
        let r = [
            [m[0][0], m[0][1], m[0][2]],
            [m[1][0], m[1][1], m[1][2]],
            [m[2][0], m[2][1], m[2][2]],
        ];
        Ok(Pose {
            rotation: Quat::from_rotation_matrix(r)?,
            translation: [m[0][3], m[1][3], m[2][3]],
        })
    }

    /// The homogeneous matrix, row-major.
    pub fn to_matrix4(&self) -> Mat4 {
        let r = self.rotation.to_matrix();
        let t = self.translation;
        [
            [r[0][0], r[0][1], r[0][2], t[0]],
            [r[1][0], r[1][1], r[1][2], t[1]],
            [r[2][0], r[2][1], r[2][2], t[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// Apply to a point: `R·p + t`.
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        let r = self.rotation.rotate(p);
        [
            r[0] + self.translation[0],
            r[1] + self.translation[1],
            r[2] + self.translation[2],
        ]
    }

    /// The inverse transform: `p ↦ Rᵀ·(p − t)`.
    pub fn inverse(&self) -> Pose {
        let ri = self.rotation.inverse();
        let t = ri.rotate(self.translation);
        Pose {
            rotation: ri,
            translation: [-t[0], -t[1], -t[2]],
        }
    }

    /// Composition `self ∘ rhs`: apply `rhs` first, then `self`.
    pub fn compose(&self, rhs: &Pose) -> Pose {
        Pose {
            rotation: self.rotation * rhs.rotation,
            translation: self.transform_point(rhs.translation),
        }
    }

    /// The same pose with its rotation on the `w ≥ 0` hemisphere.
    pub fn canonical(&self) -> Pose {
        Pose {
            rotation: self.rotation.canonical(),
            translation: self.translation,
        }
    }

    /// Interpolation at `s ∈ [0, 1]`: linear in translation, SLERP in rotation.
    pub fn interpolate(&self, other: &Pose, s: f64) -> Pose {
        let t =
            std::array::from_fn(|i| self.translation[i] + s * (other.translation[i] - self.translation[i]));
        Pose {
            rotation: self.rotation.slerp(other.rotation, s),
            translation: t,
        }
    }
}

/// A camera pose mapping **camera** coordinates to **world** coordinates. Its translation is the
/// camera centre in the world. This is what 7-Scenes `pose.txt`, TUM `groundtruth.txt` and
/// Cambridge `dataset_*.txt` store, and what every network in vidloc regresses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CamToWorld(pub Pose);

/// A camera pose mapping **world** coordinates to **camera** coordinates (extrinsics `[R|t]` of
/// the projection `x = K·(R·X + t)`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WorldToCam(pub Pose);

impl CamToWorld {
    /// The world-to-camera transform of the same camera.
    pub fn to_world_to_cam(&self) -> WorldToCam {
        WorldToCam(self.0.inverse())
    }
    /// Camera centre in world coordinates (metres).
    pub fn position(&self) -> Vec3 {
        self.0.translation
    }
    /// Camera orientation (camera axes expressed in the world).
    pub fn orientation(&self) -> Quat {
        self.0.rotation
    }
}

impl WorldToCam {
    /// The camera-to-world transform of the same camera.
    pub fn to_cam_to_world(&self) -> CamToWorld {
        CamToWorld(self.0.inverse())
    }
}
