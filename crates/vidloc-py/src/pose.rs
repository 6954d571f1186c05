//! Poses as Python sees them: a row-major 4×4 camera-to-world matrix, the unit quaternion `w x y z`
//! (canonical, `w ≥ 0`, as in the pose logs) and the camera position, all from the same
//! [`CamToWorld`]; and 4×4 matrices back into poses for the metrics.

use vidloc_geometry::{CamToWorld, GeometryError, Mat4, Pose};

/// A pose's parts as the bindings hand them out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseParts {
    /// Camera-to-world, row-major.
    pub matrix: Mat4,
    /// `w x y z`, `w ≥ 0`.
    pub quaternion_wxyz: [f64; 4],
    /// Camera centre in world coordinates, metres.
    pub translation: [f64; 3],
}

impl PoseParts {
    /// The parts of `pose` (the quaternion and translation exactly those of `frames.jsonl` and
    /// `poses.txt`).
    pub fn of(pose: &CamToWorld) -> PoseParts {
        let q = pose.orientation().canonical();
        PoseParts {
            matrix: Pose::new(q, pose.position()).to_matrix4(),
            quaternion_wxyz: q.to_wxyz(),
            translation: pose.position(),
        }
    }
}

/// A camera-to-world pose from a row-major matrix; `None` for a matrix of NaNs (the "no
/// estimate" of an estimate stack); an error for anything else that is not rigid.
pub fn from_matrix(m: &Mat4) -> Result<Option<CamToWorld>, GeometryError> {
    if m.iter().flatten().all(|v| v.is_nan()) {
        return Ok(None);
    }
    Pose::from_matrix4(m).map(|p| Some(CamToWorld(p)))
}

/// 16 row-major values as a matrix.
pub fn matrix_of(values: &[f64]) -> Mat4 {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row.copy_from_slice(&values[4 * i..4 * i + 4]);
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use vidloc_geometry::Quat;

    #[test]
    fn parts_agree_with_each_other_and_round_trip() {
        let q = Quat::from_wxyz(-0.5, 0.5, 0.5, 0.5).unwrap();
        let pose = CamToWorld(Pose::new(q, [1.0, 2.0, 3.0]));
        let parts = PoseParts::of(&pose);
        assert!(parts.quaternion_wxyz[0] >= 0.0, "canonical");
        assert_eq!(parts.translation, [1.0, 2.0, 3.0]);
        assert_eq!(
            [parts.matrix[0][3], parts.matrix[1][3], parts.matrix[2][3]],
            parts.translation
        );
        assert_eq!(parts.matrix[3], [0.0, 0.0, 0.0, 1.0]);
        let back = from_matrix(&parts.matrix).unwrap().unwrap();
        assert!((back.orientation().dot(pose.orientation()).abs() - 1.0).abs() < 1e-12);
        assert_eq!(from_matrix(&[[f64::NAN; 4]; 4]).unwrap(), None);
        assert!(from_matrix(&matrix_of(&[2.0; 16])).is_err());
    }
}
