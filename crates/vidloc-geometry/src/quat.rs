//! Unit quaternions with explicit component order.

use crate::{GeometryError, Vec3};

/// A unit quaternion `w + xi + yj + zk` representing a rotation.
///
/// Construct with [`Quat::from_wxyz`] or [`Quat::from_xyzw`]; both normalise and reject zero or
/// non-finite input. The fields are private so that every `Quat` is unit length.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Quat {
    w: f64,
    x: f64,
    y: f64,
    z: f64,
}

impl Quat {
    /// The identity rotation.
    pub const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// From components in `w x y z` order (scalar first), normalised.
    pub fn from_wxyz(w: f64, x: f64, y: f64, z: f64) -> Result<Quat, GeometryError> {
        if ![w, x, y, z].iter().all(|v| v.is_finite()) {
            return Err(GeometryError::NonFinite { what: "quaternion" });
        }
        let n = (w * w + x * x + y * y + z * z).sqrt();
        if n < 1e-12 {
            return Err(GeometryError::ZeroQuaternion);
        }
        Ok(Quat {
            w: w / n,
            x: x / n,
            y: y / n,
            z: z / n,
        })
    }

    /// From components in `x y z w` order (scalar last, as TUM RGB-D and ROS write them).
    pub fn from_xyzw(x: f64, y: f64, z: f64, w: f64) -> Result<Quat, GeometryError> {
        Quat::from_wxyz(w, x, y, z)
    }

    /// Rotation of `angle_rad` about `axis` (need not be unit length).
    pub fn from_axis_angle(axis: Vec3, angle_rad: f64) -> Result<Quat, GeometryError> {
        let n = norm3(axis);
        if n.is_nan() || n <= 1e-12 {
            return if angle_rad == 0.0 {
                Ok(Quat::IDENTITY)
            } else {
                Err(GeometryError::ZeroQuaternion)
            };
        }
        let (s, c) = (angle_rad / 2.0).sin_cos();
        Quat::from_wxyz(c, s * axis[0] / n, s * axis[1] / n, s * axis[2] / n)
    }

    /// Components in `w x y z` order.
    pub fn to_wxyz(self) -> [f64; 4] {
        [self.w, self.x, self.y, self.z]
    }

    /// Components in `x y z w` order.
    pub fn to_xyzw(self) -> [f64; 4] {
        [self.x, self.y, self.z, self.w]
    }

    /// Scalar part.
    pub fn w(self) -> f64 {
        self.w
    }

    /// The same rotation on the hemisphere `w ≥ 0` (ties at `w = 0` broken by the first non-zero
    /// of x, y, z being positive), so that equal rotations have equal components.
    pub fn canonical(self) -> Quat {
        let flip = if self.w != 0.0 {
            self.w < 0.0
        } else if self.x != 0.0 {
            self.x < 0.0
        } else if self.y != 0.0 {
            self.y < 0.0
        } else {
            self.z < 0.0
        };
        if flip { self.negated() } else { self }
    }

    /// `−q`: the same rotation, the other sign.
    pub fn negated(self) -> Quat {
        Quat {
            w: -self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// Inverse rotation (the conjugate, since the quaternion is unit length).
    pub fn inverse(self) -> Quat {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// Four-dimensional dot product `⟨self, other⟩`.
    pub fn dot(self, o: Quat) -> f64 {
        self.w * o.w + self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Rotate a vector.
    pub fn rotate(self, v: Vec3) -> Vec3 {
        let m = self.to_matrix();
        [
            m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
            m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
            m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
        ]
    }

    /// The 3×3 rotation matrix, row-major.
    pub fn to_matrix(self) -> [[f64; 3]; 3] {
        let Quat { w, x, y, z } = self;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    /// From a rotation matrix (row-major) that is already known to be a rotation (Shepperd's
    /// method, numerically stable for every angle). Use [`crate::Pose::from_matrix4`] to validate
    /// an untrusted matrix first. The result is canonical (`w ≥ 0`).
    pub fn from_rotation_matrix(m: [[f64; 3]; 3]) -> Result<Quat, GeometryError> {
        let tr = m[0][0] + m[1][1] + m[2][2];
        let (w, x, y, z);
        if tr > m[0][0].max(m[1][1]).max(m[2][2]) {
            let s = (1.0 + tr).sqrt() * 2.0;
            w = 0.25 * s;
            x = (m[2][1] - m[1][2]) / s;
            y = (m[0][2] - m[2][0]) / s;
            z = (m[1][0] - m[0][1]) / s;
        } else if m[0][0] >= m[1][1] && m[0][0] >= m[2][2] {
            let s = (1.0 + m[0][0] - m[1][1] - m[2][2]).sqrt() * 2.0;
            w = (m[2][1] - m[1][2]) / s;
            x = 0.25 * s;
            y = (m[0][1] + m[1][0]) / s;
            z = (m[0][2] + m[2][0]) / s;
        } else if m[1][1] >= m[2][2] {
            let s = (1.0 + m[1][1] - m[0][0] - m[2][2]).sqrt() * 2.0;
            w = (m[0][2] - m[2][0]) / s;
            x = (m[0][1] + m[1][0]) / s;
            y = 0.25 * s;
            z = (m[1][2] + m[2][1]) / s;
        } else {
            let s = (1.0 + m[2][2] - m[0][0] - m[1][1]).sqrt() * 2.0;
            w = (m[1][0] - m[0][1]) / s;
            x = (m[0][2] + m[2][0]) / s;
            y = (m[1][2] + m[2][1]) / s;
            z = 0.25 * s;
        }
        Ok(Quat::from_wxyz(w, x, y, z)?.canonical())
    }

    /// Angle of this rotation in radians, in `[0, π]`.
    pub fn angle_rad(self) -> f64 {
        let s = (self.x * self.x + self.y * self.y + self.z * self.z).sqrt();
        2.0 * s.atan2(self.w.abs())
    }

    /// Spherical linear interpolation along the shorter arc: `s = 0` gives `self`, `s = 1`
    /// gives `other` (up to sign).
    pub fn slerp(self, other: Quat, s: f64) -> Quat {
        let mut b = other;
        let mut d = self.dot(b);
        if d < 0.0 {
            b = b.negated();
            d = -d;
        }
        if d > 0.9995 {
            // Nearly parallel: linear interpolation, then renormalise.
            let q = Quat {
                w: self.w + s * (b.w - self.w),
                x: self.x + s * (b.x - self.x),
                y: self.y + s * (b.y - self.y),
                z: self.z + s * (b.z - self.z),
            };
            return q.renormalised();
        }
        let theta = d.acos();
        let sin_t = theta.sin();
        let ka = ((1.0 - s) * theta).sin() / sin_t;
        let kb = (s * theta).sin() / sin_t;
        Quat {
            w: ka * self.w + kb * b.w,
            x: ka * self.x + kb * b.x,
            y: ka * self.y + kb * b.y,
            z: ka * self.z + kb * b.z,
        }
        .renormalised()
    }

    fn renormalised(self) -> Quat {
        let n = self.dot(self).sqrt();
        Quat {
            w: self.w / n,
            x: self.x / n,
            y: self.y / n,
            z: self.z / n,
        }
    }
}

pub(crate) fn norm3(v: Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Hamilton product `a * b = a ⊗ b`: first rotate by `b`, then by `a`.
impl std::ops::Mul for Quat {
    type Output = Quat;

    fn mul(self, r: Quat) -> Quat {
        let (a, b) = (self, r);
        let q = Quat {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        };
        q.renormalised()
    }
}
