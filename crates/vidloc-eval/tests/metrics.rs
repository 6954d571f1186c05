//! Metrics against hand-derived answers.

mod common;
use common::*;
use vidloc_eval::{AmbiguitySplit, MethodMetrics, MetricsFile};
use vidloc_geometry::Quat;

#[test]
fn a_90_degree_rotation_and_a_3_4_5_offset() {
    let truth = pose(Quat::IDENTITY, [1.0, 1.0, 1.0]);
    let est = pose(yaw(90.0), [4.0, 5.0, 1.0]);
    let m = MethodMetrics::of(&method("m", vec![sequence("s", &[(truth, Some(est))])]));
    assert!((m.median_translation_m.unwrap() - 5.0).abs() < 1e-12);
    assert!((m.median_rotation_deg.unwrap() - 90.0).abs() < 1e-9);
    assert_eq!(m.pct_5cm_5deg, 0.0);
}

#[test]
fn q_and_minus_q_are_the_same_orientation() {
    let q = Quat::from_wxyz(0.3, -0.5, 0.7, 0.2).unwrap();
    let truth = pose(q, [0.0; 3]);
    let est = pose(q.negated(), [0.01, 0.0, 0.0]);
    let m = MethodMetrics::of(&method("m", vec![sequence("s", &[(truth, Some(est))])]));
    assert!(m.median_rotation_deg.unwrap() < 1e-6);
    assert_eq!(m.pct_2cm_2deg, 100.0);
}

#[test]
fn frames_without_estimate_count_as_infinite_errors() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let far = pose(Quat::IDENTITY, [0.0, 0.0, 1.0]);
    // Errors 0, 0, 1 m and one frame without estimate: over all four frames 0, 0, 1, ∞ with
    // median (0 + 1) / 2 = 0.5 m; over the three answered frames median 0, mean 1/3 m.
    let frames = [(t, Some(t)), (t, Some(t)), (t, Some(far)), (t, None)];
    let m = MethodMetrics::of(&method("m", vec![sequence("s", &frames)]));
    assert_eq!(m.frames, 4);
    assert_eq!(m.frames_without_estimate, 1);
    assert_eq!(m.median_translation_m, Some(0.5));
    assert_eq!(m.answered_median_translation_m, Some(0.0));
    assert!((m.answered_mean_translation_m.unwrap() - 1.0 / 3.0).abs() < 1e-12);
    assert_eq!(m.pct_5cm_5deg, 50.0);
    // Two of four without an estimate: 0, 0, ∞, ∞ -> an infinite median, reported as None.
    let half = [(t, Some(t)), (t, Some(t)), (t, None), (t, None)];
    let h = MethodMetrics::of(&method("m", vec![sequence("s", &half)]));
    assert_eq!(h.median_translation_m, None);
    assert_eq!(h.answered_median_translation_m, Some(0.0));
    let none = MethodMetrics::of(&method("m", vec![sequence("s", &[(t, None)])]));
    assert_eq!(none.median_translation_m, None);
    assert_eq!(none.answered_median_translation_m, None);
    assert_eq!(none.pct_5cm_5deg, 0.0);
}

#[test]
fn metrics_json_round_trips_and_is_grouped_by_scene_then_method() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let mut file = MetricsFile::default();
    file.add_scene(
        "room",
        &[method("PoseNet", vec![sequence("s", &[(t, Some(t)), (t, None)])])],
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("metrics.json");
    file.write(&path).unwrap();
    let back = MetricsFile::read(&path).unwrap();
    assert_eq!(back, file);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(json["scenes"]["room"]["PoseNet"]["frames_without_estimate"], 1);
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temporary file left behind"
    );
}

#[test]
fn the_ambiguity_split_counts_each_part_over_its_own_frames() {
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let far = pose(Quat::IDENTITY, [0.0, 0.0, 1.0]);
    // Frames 0–3 of `s`; 1 and 2 are ambiguous. Ambiguous: errors 1 m and none → median ∞,
    // one without estimate. Elsewhere: 0 and 0 → median 0, all answered, all within 2 cm/2°.
    let frames = [(t, Some(t)), (t, Some(far)), (t, None), (t, Some(t))];
    let m = method("SCoRe Forest", vec![sequence("s", &frames)]);
    let ambiguous = [("s".to_string(), 1), ("s".to_string(), 2)].into();
    let split = AmbiguitySplit::of(&m, &ambiguous);
    assert_eq!(
        (split.ambiguous.frames, split.ambiguous.frames_without_estimate),
        (2, 1)
    );
    assert_eq!(split.ambiguous.median_translation_m, None);
    assert_eq!(split.ambiguous.answered_median_translation_m, Some(1.0));
    assert_eq!(
        (split.elsewhere.frames, split.elsewhere.frames_without_estimate),
        (2, 0)
    );
    assert_eq!(split.elsewhere.median_translation_m, Some(0.0));
    assert_eq!(split.elsewhere.pct_2cm_2deg, 100.0);
    // In metrics.json under "ambiguity", and read back; a file without ambiguous frames has no
    // such key.
    let mut file = MetricsFile::default();
    file.add_scene("aliased", std::slice::from_ref(&m));
    file.add_ambiguity("aliased", std::slice::from_ref(&m), &ambiguous);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("metrics.json");
    file.write(&path).unwrap();
    assert_eq!(MetricsFile::read(&path).unwrap(), file);
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        json["ambiguity"]["aliased"]["SCoRe Forest"]["ambiguous"]["frames_without_estimate"],
        1
    );
    let mut plain = MetricsFile::default();
    plain.add_scene("aliased", &[m]);
    plain.write(&path).unwrap();
    assert!(!std::fs::read_to_string(&path).unwrap().contains("ambiguity"));
}
