//! Kabsch: the least-squares rigid transform between two matched 3-D point sets.
//!
//! Both the RANSAC hypotheses (three correspondences) and their refinement (all inliers) are
//! solved with it: given camera-space points `a_i` and world points `b_i`, it finds the rotation
//! `R` and translation `t` minimising `Σ ‖R·a_i + t − b_i‖²` in closed form from the SVD of the
//! cross-covariance, with the determinant fix that rules out reflections.

use nalgebra::{Matrix3, Vector3};
use vidloc_geometry::{Pose, Quat, Vec3};

/// Ratio of the second to the first singular value of the centred cross-covariance below which
/// the source points count as collinear (the rotation about their line is then undetermined).
const COLLINEAR_RATIO: f64 = 1e-10;

/// The rigid transform `p ↦ R·p + t` that maps `src[i]` closest to `dst[i]` in the least-squares
/// sense. `None` when there are fewer than three pairs, the lengths differ, a value is not
/// finite, or the points are (numerically) collinear or coincident.
pub fn kabsch(src: &[Vec3], dst: &[Vec3]) -> Option<Pose> {
    let n = src.len();
    if n < 3 || dst.len() != n {
        return None;
    }
    // Weights of 1 change no bit: `x · 1.0` is `x`, and the weights' sum is `n` exactly.
    fit(src, dst, |_| 1.0, n as f64)
}

/// [`kabsch`] minimising `Σ w_i ‖R·a_i + t − b_i‖²` (weights ≥ 0; pairs of weight 0 take no
/// part). `None` as for [`kabsch`], or when fewer than three pairs have a positive weight.
pub fn kabsch_weighted(src: &[Vec3], dst: &[Vec3], weights: &[f64]) -> Option<Pose> {
    let n = src.len();
    if n < 3 || dst.len() != n || weights.len() != n {
        return None;
    }
    if weights.iter().filter(|w| **w > 0.0).count() < 3 || weights.iter().any(|w| w.is_nan() || *w < 0.0) {
        return None;
    }
    fit(src, dst, |i| weights[i], weights.iter().sum())
}

/// The weighted fit of `src` onto `dst`, `weight(i)` the weight of pair `i` and `total` their sum.
fn fit(src: &[Vec3], dst: &[Vec3], weight: impl Fn(usize) -> f64, total: f64) -> Option<Pose> {
    let centroid = |pts: &[Vec3]| {
        let mut c = Vector3::zeros();
        for (i, p) in pts.iter().enumerate() {
            c += Vector3::from(*p) * weight(i);
        }
        c / total
    };
    let ca = centroid(src);
    let cb = centroid(dst);
    let mut h = Matrix3::<f64>::zeros();
    for (i, (a, b)) in src.iter().zip(dst).enumerate() {
        h += (Vector3::from(*a) - ca) * ((Vector3::from(*b) - cb) * weight(i)).transpose();
    }
    solve(h, ca, cb)
}

/// The rotation from the centred cross-covariance `h` and the translation between the centroids.
fn solve(h: Matrix3<f64>, ca: Vector3<f64>, cb: Vector3<f64>) -> Option<Pose> {
    if !h.iter().all(|v| v.is_finite()) {
        return None;
    }
    let svd = h.svd(true, true);
    let s = svd.singular_values;
    if s[0] <= 0.0 || s[1] <= COLLINEAR_RATIO * s[0] {
        return None;
    }
    let (u, v_t) = (svd.u?, svd.v_t?);
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    let t = cb - r * ca;
    let rows = [
        [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
        [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
        [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
    ];
    let rotation = Quat::from_rotation_matrix(rows).ok()?;
    Some(Pose::new(rotation, [t[0], t[1], t[2]]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_pose(rng: &mut ChaCha8Rng) -> Pose {
        let axis = [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ];
        let q = Quat::from_axis_angle(axis, rng.random_range(-3.0..3.0)).unwrap();
        Pose::new(
            q,
            [
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
                rng.random_range(-5.0..5.0),
            ],
        )
    }

    fn assert_close(a: &Pose, b: &Pose, tol: f64) {
        let (ma, mb) = (a.to_matrix4(), b.to_matrix4());
        for i in 0..3 {
            for j in 0..4 {
                assert!(
                    (ma[i][j] - mb[i][j]).abs() < tol,
                    "entry ({i},{j}): {} vs {}",
                    ma[i][j],
                    mb[i][j]
                );
            }
        }
    }

    #[test]
    fn recovers_known_rigid_transform_to_1e9() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..50 {
            let truth = random_pose(&mut rng);
            let n = rng.random_range(3..40);
            let src: Vec<Vec3> = (0..n)
                .map(|_| {
                    [
                        rng.random_range(-2.0..2.0),
                        rng.random_range(-2.0..2.0),
                        rng.random_range(0.5..4.0),
                    ]
                })
                .collect();
            let dst: Vec<Vec3> = src.iter().map(|p| truth.transform_point(*p)).collect();
            let est = kabsch(&src, &dst).expect("non-degenerate points");
            assert_close(&est, &truth, 1e-9);
        }
    }

    #[test]
    fn planar_points_give_a_rotation_not_a_reflection() {
        // Four coplanar points: both a rotation and a reflection fit exactly; the det fix must
        // return the rotation.
        let truth = Pose::new(
            Quat::from_axis_angle([0.3, -1.0, 0.2], 2.5).unwrap(),
            [1.0, -2.0, 0.5],
        );
        let src = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 1.0, 1.0]];
        let dst: Vec<Vec3> = src.iter().map(|p| truth.transform_point(*p)).collect();
        assert_close(&kabsch(&src, &dst).unwrap(), &truth, 1e-9);
    }

    #[test]
    fn least_squares_under_noise_beats_noise_level() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let truth = random_pose(&mut rng);
        let src: Vec<Vec3> = (0..2000)
            .map(|_| {
                [
                    rng.random_range(-2.0..2.0),
                    rng.random_range(-2.0..2.0),
                    rng.random_range(0.5..4.0),
                ]
            })
            .collect();
        let dst: Vec<Vec3> = src
            .iter()
            .map(|p| {
                let q = truth.transform_point(*p);
                [
                    q[0] + rng.random_range(-0.01..0.01),
                    q[1] + rng.random_range(-0.01..0.01),
                    q[2] + rng.random_range(-0.01..0.01),
                ]
            })
            .collect();
        assert_close(&kabsch(&src, &dst).unwrap(), &truth, 2e-3);
    }

    #[test]
    fn degenerate_inputs_are_refused() {
        let line = [[0.0, 0.0, 1.0], [1.0, 1.0, 2.0], [2.0, 2.0, 3.0]];
        assert!(kabsch(&line, &line).is_none(), "collinear");
        let same = [[1.0, 2.0, 3.0]; 4];
        assert!(kabsch(&same, &same).is_none(), "coincident");
        assert!(kabsch(&line[..2], &line[..2]).is_none(), "two points");
        assert!(kabsch(&line, &line[..2]).is_none(), "length mismatch");
        let nan = [[f64::NAN, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert!(kabsch(&nan, &nan).is_none(), "NaN");
    }
}
