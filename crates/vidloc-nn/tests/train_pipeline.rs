//! Per-channel colour gains act in pixel space and leave depth alone.

use vidloc_nn::train::pipeline::apply_channel_gains;

fn close(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
}

#[test]
fn channel_gains_scale_pixels_and_skip_depth() {
    // Two RGB-D frames of two pixels each, channels r g b d.
    let plane = 2;
    let mut frames: Vec<f32> = vec![
        -1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.5, 0.0, // frame 0
        0.5, -0.5, 0.0, 1.0, -1.0, 0.2, 1.0, 3.0, // frame 1
    ];
    let original = frames.clone();
    apply_channel_gains(&mut frames, 4, plane, [1.0, 1.0, 1.0]);
    assert!(close(&frames, &original), "unit gains change nothing");
    apply_channel_gains(&mut frames, 4, plane, [0.5, 1.2, 1.0]);
    // x' = (x + 1)·g − 1: black (−1) stays black, mid-grey (0) at g = 0.5 becomes −0.5.
    assert!(
        close(&frames[0..4], &[-1.0, -0.5, 0.2, 0.2]),
        "{:?}",
        &frames[0..4]
    );
    assert!(
        close(&frames[4..8], &original[4..8]),
        "blue at gain 1 and depth untouched"
    );
    // Second frame: red 0.5 → 1.5·0.5 − 1, −0.5 → −0.75; green 0 → 0.2, 1 → 1.4.
    assert!(
        close(&frames[8..12], &[-0.25, -0.75, 0.2, 1.4]),
        "{:?}",
        &frames[8..12]
    );
    assert_eq!(
        &frames[14..16],
        &original[14..16],
        "second frame's depth untouched"
    );
}
