//! The forest on the synthetic distinctive room (vidloc-synth's `room` preset, 160×120 RGB-D):
//! trained on the training sequences, it relocalizes the held-out test sequence to a few
//! centimetres and under two degrees (median), and refuses the frames it cannot place.

use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_forest::{ForestConfig, LocalizeConfig, TreeConfig};
use vidloc_geometry::{ErrorSummary, frame_error};
use vidloc_synth::{Preset, SynthOptions, render_scene};

#[test]
fn relocalizes_the_test_sequence_of_the_synthetic_room() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("room");
    // Four walks of 200 frames: three train, one test.
    let opts = SynthOptions {
        seed: 3,
        sequences: 4,
        frames: 200,
        width: 160,
        height: 120,
        ..SynthOptions::default()
    };
    render_scene(Preset::Room, &opts, &root, &|| {}).unwrap();
    let dataset = Dataset::open(&root).unwrap();
    let config = ForestConfig {
        trees: 3,
        frames_per_tree: 150,
        pixels_per_frame: 800,
        tree: TreeConfig {
            max_depth: 14,
            features_per_node: 48,
            min_samples_leaf: 4,
            ..TreeConfig::default()
        },
        seed: 1,
    };
    let forest = train_on_dataset(&dataset, &config).unwrap();
    let localize = LocalizeConfig {
        pixels: 1500,
        ..LocalizeConfig::default()
    };
    let estimates = localize_split(&forest, &dataset, Split::Test, &localize, 0).unwrap();
    let truth: Vec<_> = dataset.frames(Split::Test).map(|f| f.pose).collect();
    let results: Vec<_> = estimates.iter().flat_map(|s| s.frames.iter()).collect();
    assert_eq!(results.len(), truth.len());
    let errors: Vec<_> = results
        .iter()
        .zip(&truth)
        .filter_map(|(e, t)| e.result.as_ref().ok().map(|p| frame_error(&p.pose, t)))
        .collect();
    let missing = truth.len() - errors.len();
    let s = ErrorSummary::from_errors(&errors);
    let ms: f64 = results.iter().map(|r| r.localize_ms).sum::<f64>() / results.len() as f64;
    eprintln!(
        "{missing}/{} without estimate; {s:?}; train {:.1} s; {ms:.1} ms/frame",
        truth.len(),
        forest.info.train_seconds
    );
    assert!(
        s.median_translation_m <= 0.05 && s.median_rotation_deg <= 2.0,
        "{s:?}"
    );
    // The forest's known weakness: part of the test walk sees a wall from angles the training
    // walks did not, and RANSAC finds no pose there (about 30 % of frames with this seed). Those
    // frames must be refused, not answered wrongly.
    assert!(
        10 * missing <= 4 * truth.len(),
        "{missing} of {} frames without estimate",
        truth.len()
    );
    assert!(s.pct_10cm_5deg >= 90.0, "accepted poses must be right: {s:?}");
}
