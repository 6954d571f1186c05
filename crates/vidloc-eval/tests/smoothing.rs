//! The smoothing baseline: it smooths, respects q ≡ −q, fills gaps, and λ is chosen on the data
//! it is given.

mod common;
use common::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_eval::smoothing::{
    SmoothingLambdas, default_lambda_grid, select_lambdas, smooth_method, smooth_sequence,
};
use vidloc_eval::{MethodMetrics, SequenceResult};
use vidloc_geometry::{CamToWorld, rotation_error_deg};

/// A camera moving along x at 0.3 m/s while yawing at 20°/s, with noisy estimates whose
/// quaternion sign alternates frame to frame.
fn noisy_track(name: &str, n: usize, seed: u64) -> SequenceResult {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let frames: Vec<(CamToWorld, Option<CamToWorld>)> = (0..n)
        .map(|i| {
            let t = i as f64 / 30.0;
            let truth = pose(yaw(20.0 * t), [0.3 * t, 1.0, 0.0]);
            let noise = |rng: &mut ChaCha8Rng| rng.random_range(-0.1..0.1);
            let mut q = yaw(20.0 * t + 5.0 * rng.random_range(-1.0..1.0));
            if i % 2 == 1 {
                q = q.negated();
            }
            let est = pose(
                q,
                [0.3 * t + noise(&mut rng), 1.0 + noise(&mut rng), noise(&mut rng)],
            );
            (truth, Some(est))
        })
        .collect();
    sequence(name, &frames)
}

#[test]
fn smoothing_reduces_the_error_of_noisy_estimates_despite_sign_flips() {
    let seq = noisy_track("s", 150, 1);
    let raw = MethodMetrics::of(&method("raw", vec![seq.clone()]));
    let lambdas = SmoothingLambdas {
        translation: 1e-2,
        rotation: 1e-2,
    };
    let smoothed = smooth_method(&method("raw", vec![seq]), lambdas, "Smoothing baseline").unwrap();
    let m = MethodMetrics::of(&smoothed);
    assert_eq!(smoothed.method, "Smoothing baseline");
    assert!(
        m.median_translation_m.unwrap() < 0.6 * raw.median_translation_m.unwrap(),
        "{m:?} vs {raw:?}"
    );
    // Averaging components of q and −q without sign alignment would cancel them; aligned, the
    // rotation error drops too.
    assert!(
        m.median_rotation_deg.unwrap() < 0.6 * raw.median_rotation_deg.unwrap(),
        "{m:?} vs {raw:?}"
    );
}

#[test]
fn frames_without_estimate_get_the_splines_value() {
    let t = |i: usize| pose(yaw(10.0 * i as f64), [i as f64, 0.0, 0.0]);
    let times: Vec<f64> = (0..5).map(|i| i as f64).collect();
    let est = vec![Some(t(0)), Some(t(1)), None, Some(t(3)), Some(t(4))];
    let out = smooth_sequence(
        &times,
        &est,
        SmoothingLambdas {
            translation: 0.0,
            rotation: 0.0,
        },
    )
    .unwrap();
    let filled = out[2].unwrap();
    // Linear motion and linear yaw: the interpolating spline through the others is exact in
    // position and within a fraction of a degree in rotation (components are not linear in angle).
    assert!((filled.position()[0] - 2.0).abs() < 1e-9);
    assert!(rotation_error_deg(filled.orientation(), yaw(20.0)) < 0.5);
}

#[test]
fn lambda_chosen_on_training_sequences_helps_on_held_out_sequences() {
    let train = vec![noisy_track("a", 120, 2), noisy_track("b", 120, 3)];
    let search = select_lambdas(&train, &default_lambda_grid()).unwrap();
    let smallest = default_lambda_grid()[0];
    assert!(search.chosen.translation > smallest, "{search:?}");
    let (i, _) = search
        .grid
        .iter()
        .enumerate()
        .find(|(_, l)| **l == search.chosen.translation)
        .unwrap();
    assert!(
        search
            .median_translation_m
            .iter()
            .all(|v| *v >= search.median_translation_m[i])
    );
    let test = method("PoseNet", vec![noisy_track("c", 120, 4)]);
    let raw = MethodMetrics::of(&test).median_translation_m.unwrap();
    let smoothed = MethodMetrics::of(&smooth_method(&test, search.chosen, "s").unwrap())
        .median_translation_m
        .unwrap();
    assert!(smoothed < 0.7 * raw, "{smoothed} vs {raw}");
}
