//! Law-style tests of quaternions and poses over fixed and seeded cases.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_geometry::*;

fn random_quat(rng: &mut impl Rng) -> Quat {
    loop {
        let v: [f64; 4] = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
        if let Ok(q) = Quat::from_wxyz(v[0], v[1], v[2], v[3]) {
            return q;
        }
    }
}

fn random_pose(rng: &mut impl Rng) -> Pose {
    Pose::new(
        random_quat(rng),
        std::array::from_fn(|_| rng.random_range(-5.0..5.0)),
    )
}

fn fixed_poses() -> Vec<Pose> {
    let q = |w, x, y, z| Quat::from_wxyz(w, x, y, z).unwrap();
    vec![
        Pose::IDENTITY,
        Pose::new(q(0.0, 1.0, 0.0, 0.0), [1.0, 2.0, 3.0]), // 180° about x: w = 0 edge case
        Pose::new(q(0.0, 0.0, 0.0, 1.0), [0.0, 0.0, -1.0]),
        Pose::new(q(1.0, 1.0, 0.0, 0.0), [0.5, -0.5, 0.0]), // 90° about x
        Pose::new(q(-0.3, 0.1, 0.9, -0.2), [0.0, 0.0, 0.0]), // w < 0
    ]
}

fn all_poses() -> Vec<Pose> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut v = fixed_poses();
    v.extend((0..200).map(|_| random_pose(&mut rng)));
    v
}

fn assert_same_pose(a: &Pose, b: &Pose, tol: f64) {
    assert!(
        translation_error(a.translation, b.translation) < tol,
        "{a:?} vs {b:?}"
    );
    assert!(
        rotation_error_deg(a.rotation, b.rotation) < tol.to_degrees().max(1e-5),
        "{a:?} vs {b:?}"
    );
}

#[test]
fn matrix_round_trip_preserves_pose() {
    for p in all_poses() {
        let back = Pose::from_matrix4(&p.to_matrix4()).unwrap();
        assert_same_pose(&p, &back, 1e-9);
        assert!(
            back.rotation.w() >= 0.0,
            "from_matrix4 returns the canonical hemisphere"
        );
    }
}

#[test]
fn inverse_composes_to_identity() {
    for p in all_poses() {
        assert_same_pose(&p.compose(&p.inverse()), &Pose::IDENTITY, 1e-9);
        assert_same_pose(&p.inverse().compose(&p), &Pose::IDENTITY, 1e-9);
        assert_same_pose(&p.inverse().inverse(), &p, 1e-9);
    }
}

#[test]
fn composition_matches_matrix_product_and_is_associative() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..100 {
        let (a, b, c) = (
            random_pose(&mut rng),
            random_pose(&mut rng),
            random_pose(&mut rng),
        );
        let (ma, mb) = (a.to_matrix4(), b.to_matrix4());
        let mut prod = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                prod[i][j] = (0..4).map(|k| ma[i][k] * mb[k][j]).sum();
            }
        }
        assert_same_pose(&a.compose(&b), &Pose::from_matrix4(&prod).unwrap(), 1e-9);
        assert_same_pose(&a.compose(&b).compose(&c), &a.compose(&b.compose(&c)), 1e-9);
        let p = [rng.random_range(-3.0..3.0), 0.5, -1.0];
        let lhs = a.compose(&b).transform_point(p);
        let rhs = a.transform_point(b.transform_point(p));
        assert!(translation_error(lhs, rhs) < 1e-9);
    }
}

#[test]
fn double_cover_q_and_minus_q_are_the_same_rotation() {
    for p in all_poses() {
        let q = p.rotation;
        assert!(rotation_error_deg(q, q.negated()) < 1e-6);
        assert_eq!(q.canonical(), q.negated().canonical());
        let v = [0.3, -1.2, 2.0];
        assert!(translation_error(q.rotate(v), q.negated().rotate(v)) < 1e-12);
        assert!(q.canonical().w() >= 0.0);
    }
}

#[test]
fn component_orders_are_explicit() {
    let a = Quat::from_wxyz(0.5, 0.5, -0.5, 0.5).unwrap();
    let b = Quat::from_xyzw(0.5, -0.5, 0.5, 0.5).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.to_wxyz(), [0.5, 0.5, -0.5, 0.5]);
    assert_eq!(a.to_xyzw(), [0.5, -0.5, 0.5, 0.5]);
}

#[test]
fn hand_derived_rotation_errors() {
    let id = Quat::IDENTITY;
    let rx90 = Quat::from_axis_angle([1.0, 0.0, 0.0], std::f64::consts::FRAC_PI_2).unwrap();
    assert!((rotation_error_deg(id, rx90) - 90.0).abs() < 1e-9);
    let rz180 = Quat::from_wxyz(0.0, 0.0, 0.0, 1.0).unwrap();
    assert!((rotation_error_deg(id, rz180) - 180.0).abs() < 1e-9);
    // 90° about x maps y to z.
    let v = rx90.rotate([0.0, 1.0, 0.0]);
    assert!(translation_error(v, [0.0, 0.0, 1.0]) < 1e-12);
    // A product of two 45° turns about the same axis is a 90° turn.
    let rx45 = Quat::from_axis_angle([2.0, 0.0, 0.0], std::f64::consts::FRAC_PI_4).unwrap();
    assert!(rotation_error_deg(rx45 * rx45, rx90) < 1e-9);
    // Rounding past |dot| = 1 must not give NaN.
    assert_eq!(rotation_error_deg(rx90, rx90), 0.0);
    assert!((translation_error([0.0, 0.0, 0.0], [3.0, 4.0, 0.0]) - 5.0).abs() < 1e-12);
}

#[test]
fn slerp_is_geodesic() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..100 {
        let (a, b) = (random_quat(&mut rng), random_quat(&mut rng));
        let total = rotation_error_deg(a, b);
        assert!(rotation_error_deg(a.slerp(b, 0.0), a) < 1e-6);
        assert!(rotation_error_deg(a.slerp(b, 1.0), b) < 1e-6);
        let s = rng.random_range(0.0..1.0);
        let m = a.slerp(b, s);
        assert!((rotation_error_deg(a, m) - s * total).abs() < 1e-6);
        // Works the same with the other sign of b (shorter arc).
        assert!(rotation_error_deg(a.slerp(b.negated(), s), m) < 1e-6);
    }
}

#[test]
fn camera_newtypes_invert_each_other() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for _ in 0..50 {
        let c2w = CamToWorld(random_pose(&mut rng));
        let w2c = c2w.to_world_to_cam();
        // The camera centre maps to the camera origin.
        let o = w2c.0.transform_point(c2w.position());
        assert!(o.iter().all(|v| v.abs() < 1e-9));
        assert_same_pose(&w2c.to_cam_to_world().0, &c2w.0, 1e-9);
    }
}

#[test]
fn invalid_matrices_are_rejected() {
    let mut m = Pose::IDENTITY.to_matrix4();
    m[0][0] = 2.0;
    assert!(matches!(
        Pose::from_matrix4(&m),
        Err(GeometryError::NotOrthonormal { .. })
    ));
    let mut m = Pose::IDENTITY.to_matrix4();
    m[2][2] = -1.0; // reflection
    assert!(matches!(
        Pose::from_matrix4(&m),
        Err(GeometryError::NotProperRotation { .. })
    ));
    let mut m = Pose::IDENTITY.to_matrix4();
    m[3][0] = 1.0;
    assert!(matches!(
        Pose::from_matrix4(&m),
        Err(GeometryError::BadLastRow { .. })
    ));
    let mut m = Pose::IDENTITY.to_matrix4();
    m[1][3] = f64::NAN;
    assert!(matches!(
        Pose::from_matrix4(&m),
        Err(GeometryError::NonFinite { .. })
    ));
    assert!(matches!(
        Quat::from_wxyz(0.0, 0.0, 0.0, 0.0),
        Err(GeometryError::ZeroQuaternion)
    ));
}

#[test]
fn summary_statistics_hand_derived() {
    let e = |t, r| FrameError {
        translation_m: t,
        rotation_deg: r,
    };
    let errs = [e(0.01, 1.0), e(0.04, 4.0), e(0.08, 3.0), e(0.5, 20.0)];
    let s = ErrorSummary::from_errors(&errs);
    assert_eq!(s.frames, 4);
    assert!((s.median_translation_m - 0.06).abs() < 1e-12);
    assert!((s.median_rotation_deg - 3.5).abs() < 1e-12);
    assert!((s.answered_mean_translation_m - 0.1575).abs() < 1e-12);
    assert_eq!(s.pct_2cm_2deg, 25.0);
    assert_eq!(s.pct_5cm_5deg, 50.0);
    assert_eq!(s.pct_10cm_5deg, 75.0);
    assert!(ErrorSummary::from_errors(&[]).median_translation_m.is_nan());
}

#[test]
fn quaternion_mean_ignores_signs() {
    let a = Quat::from_axis_angle([0.0, 0.0, 1.0], 0.2).unwrap();
    let b = Quat::from_axis_angle([0.0, 0.0, 1.0], 0.4).unwrap();
    let m = mean_quaternion(&[a, b.negated()]).unwrap();
    let expect = Quat::from_axis_angle([0.0, 0.0, 1.0], 0.3).unwrap();
    assert!(rotation_error_deg(m, expect) < 1e-6);
    assert_eq!(
        mean_translation(&[[0.0, 0.0, 0.0], [2.0, 4.0, -2.0]]),
        Some([1.0, 2.0, -1.0])
    );
}

#[test]
fn pose_interpolation_midpoint() {
    let a = Pose::new(Quat::IDENTITY, [0.0, 0.0, 0.0]);
    let b = Pose::new(
        Quat::from_axis_angle([0.0, 1.0, 0.0], 1.0).unwrap(),
        [2.0, 0.0, 0.0],
    );
    let m = a.interpolate(&b, 0.5);
    assert!(translation_error(m.translation, [1.0, 0.0, 0.0]) < 1e-12);
    assert!((rotation_error_deg(m.rotation, Quat::IDENTITY) - 0.5f64.to_degrees()).abs() < 1e-9);
}
