//! Averages of positions and orientations (for MC-dropout sampling and ensembles).

use crate::{Quat, Vec3};
use nalgebra::{Matrix4, SymmetricEigen};

/// Arithmetic mean of positions; `None` when empty.
pub fn mean_translation(ts: &[Vec3]) -> Option<Vec3> {
    if ts.is_empty() {
        return None;
    }
    let n = ts.len() as f64;
    Some(std::array::from_fn(|i| ts.iter().map(|t| t[i]).sum::<f64>() / n))
}

/// Mean orientation by the eigenvector method (Markley et al. 2007): the eigenvector of the
/// largest eigenvalue of `Σ qᵢqᵢᵀ`. Insensitive to the sign of each `qᵢ`, unlike averaging
/// components. Returned canonical (`w ≥ 0`); `None` when empty.
pub fn mean_quaternion(qs: &[Quat]) -> Option<Quat> {
    if qs.is_empty() {
        return None;
    }
    let mut m = Matrix4::<f64>::zeros();
    for q in qs {
        let v = nalgebra::Vector4::from(q.to_wxyz());
        m += v * v.transpose();
    }
    let eig = SymmetricEigen::new(m);
    let (imax, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let v = eig.eigenvectors.column(imax);
    Quat::from_wxyz(v[0], v[1], v[2], v[3]).ok().map(Quat::canonical)
}
