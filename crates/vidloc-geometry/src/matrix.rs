//! Validation of homogeneous 4×4 matrices as rigid transforms.

use crate::GeometryError;

/// A row-major homogeneous 4×4 matrix, as stored in 7-Scenes `pose.txt` files.
pub type Mat4 = [[f64; 4]; 4];

/// Default tolerance on `max |RᵀR − I|` and on the last row. Real 7-Scenes poses (KinectFusion
/// output written with 7 significant digits) deviate from orthonormal by up to ~1.5e-4 in the
/// stairs sample; 1e-3 accepts them and still rejects scaled, sheared or mirrored matrices.
/// Readers of a dataset known to be noisier pass their own tolerance to
/// [`crate::Pose::from_matrix4_tol`].
pub const ORTHONORMAL_TOLERANCE: f64 = 1e-3;

/// Checks that `m` is a rigid transform: finite, orthonormal rotation block within `tol`,
/// determinant +1, last row `0 0 0 1`.
pub(crate) fn validate_rigid(m: &Mat4, tol: f64) -> Result<(), GeometryError> {
    if !m.iter().flatten().all(|v| v.is_finite()) {
        return Err(GeometryError::NonFinite { what: "matrix" });
    }
    let last = m[3];
    if (last[0].abs().max(last[1].abs()).max(last[2].abs())) > tol || (last[3] - 1.0).abs() > tol {
        return Err(GeometryError::BadLastRow { row: last });
    }
    let mut deviation = 0.0f64;
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| m[k][i] * m[k][j]).sum();
            let target = if i == j { 1.0 } else { 0.0 };
            deviation = deviation.max((dot - target).abs());
        }
    }
    if deviation > tol {
        return Err(GeometryError::NotOrthonormal {
            deviation,
            tolerance: tol,
        });
    }
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if det < 0.0 {
        return Err(GeometryError::NotProperRotation { det });
    }
    Ok(())
}
