//! Pose statistics come from the training split only and round-trip through JSON.

mod common;

use vidloc_data::{Dataset, PoseStats};

#[test]
fn statistics_use_training_frames_only() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let stats = PoseStats::from_dataset(&ds).unwrap();
    // Training sequence 1: positions (1, i/10, 2) for i = 0, 1, 2 (test sequence 2 has x = 2).
    let expected_std_y = (2.0f64 / 3.0).sqrt() * 0.1;
    assert!((stats.mean[0] - 1.0).abs() < 1e-12 && (stats.mean[1] - 0.1).abs() < 1e-12);
    assert!(stats.std[0].abs() < 1e-12 && (stats.std[1] - expected_std_y).abs() < 1e-12);
    let n = stats.normalize([1.0, 0.2, 2.0]);
    assert!((n[1] - 0.1 / expected_std_y).abs() < 1e-9 && n[0] == 0.0);
    let back = stats.denormalize(n);
    assert!((back[1] - 0.2).abs() < 1e-12);
    // Opening the dataset wrote nothing.
    assert!(!root.join("pose_stats.json").exists());
    let path = tmp.path().join("pose_stats.json");
    stats.save(&path).unwrap();
    assert_eq!(PoseStats::load(&path).unwrap(), stats);
    std::fs::write(&path, "{\"mean\": [0, 0]}").unwrap();
    let e = PoseStats::load(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!("{}:1: bad pose statistics", path.display())),
        "{e}"
    );
}
