//! Why a matrix or quaternion was refused.

/// A value that cannot be a rigid pose or a rotation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// A component is NaN or infinite.
    #[error("non-finite value in {what}")]
    NonFinite { what: &'static str },
    /// A quaternion of (near) zero length has no direction.
    #[error("quaternion has zero length")]
    ZeroQuaternion,
    /// The rotation block is not orthonormal: `max |RᵀR − I|` exceeds the tolerance.
    #[error("rotation block is not orthonormal (max |RᵀR − I| = {deviation:.2e}, tolerance {tolerance:.0e})")]
    NotOrthonormal { deviation: f64, tolerance: f64 },
    /// The rotation block is a reflection.
    #[error("rotation block has determinant {det:.4}, expected +1")]
    NotProperRotation { det: f64 },
    /// The last row of a homogeneous matrix is not `0 0 0 1`.
    #[error("last row is [{}, {}, {}, {}], expected [0, 0, 0, 1]", .row[0], .row[1], .row[2], .row[3])]
    BadLastRow { row: [f64; 4] },
}
