//! Roll, pitch, yaw of known rotations (the figures' angle wrapping is tested in `plots::series`).

use vidloc_eval::euler::roll_pitch_yaw_deg;
use vidloc_geometry::Quat;

#[test]
fn single_axis_rotations() {
    let about =
        |axis: [f64; 3], deg: f64| roll_pitch_yaw_deg(Quat::from_axis_angle(axis, deg.to_radians()).unwrap());
    let close = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
    assert!(close(about([0.0, 0.0, 1.0], 90.0), [0.0, 0.0, 90.0]));
    assert!(close(about([0.0, 1.0, 0.0], 30.0), [0.0, 30.0, 0.0]));
    assert!(close(about([1.0, 0.0, 0.0], -45.0), [-45.0, 0.0, 0.0]));
}
