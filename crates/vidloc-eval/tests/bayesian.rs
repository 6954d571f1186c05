//! Aggregation of MC-dropout samples.

mod common;
use common::*;
use vidloc_eval::bayesian::aggregate_samples;
use vidloc_geometry::{Quat, rotation_error_deg};

#[test]
fn mean_and_spread_of_symmetric_samples() {
    // Positions (0,0,0) and (2,0,0): mean (1,0,0), variance (1,0,0). Yaw ±10° about identity,
    // one of them written as −q: mean identity, RMS angle 10°.
    let samples = [
        pose(yaw(10.0), [0.0; 3]),
        pose(yaw(-10.0).negated(), [2.0, 0.0, 0.0]),
    ];
    let a = aggregate_samples(&samples).unwrap();
    assert_eq!(a.samples, 2);
    assert!((a.pose.position()[0] - 1.0).abs() < 1e-12);
    assert!((a.translation_var[0] - 1.0).abs() < 1e-12 && a.translation_var[1] == 0.0);
    assert!(rotation_error_deg(a.pose.orientation(), Quat::IDENTITY) < 1e-9);
    assert!((a.rotation_std_deg.unwrap() - 10.0).abs() < 1e-9);
    assert!(aggregate_samples(&[]).is_none());
}
