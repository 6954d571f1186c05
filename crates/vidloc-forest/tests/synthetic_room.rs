//! The forest on the synthetic distinctive room (vidloc-synth's `room` preset, 160×120 RGB-D):
//! trained on three walks, it relocalizes the held-out fourth walk, whose views lie within about
//! half a metre and 15° of training views (seed 2). With this test's small forest (2 trees of
//! depth 14, 48 split candidates; 28 % of the frames without an estimate when measured) the
//! median over all frames (a frame without one counting as infinite error) is a few centimetres
//! and every accepted pose is right; the full-size forest's numbers are in the README.

use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_forest::{ForestConfig, LocalizeConfig, TreeConfig};
use vidloc_geometry::{ErrorSummary, frame_error};
use vidloc_synth::{Preset, SynthOptions, render_scene};

#[test]
fn relocalizes_nearly_every_frame_of_the_test_walk() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("room");
    // Four walks of 150 frames (5 s each): three train, one test.
    let opts = SynthOptions {
        seed: 2,
        sequences: 4,
        frames: 150,
        width: 160,
        height: 120,
        ..SynthOptions::default()
    };
    render_scene(Preset::Room, &opts, &root, &|| {}).unwrap();
    let dataset = Dataset::open(&root).unwrap();
    let config = ForestConfig {
        trees: 2,
        frames_per_tree: 150,
        pixels_per_frame: 500,
        refill_pixels_per_frame: 4000,
        refill_frames: 0,
        tree: TreeConfig {
            max_depth: 14,
            features_per_node: 48,
            ..TreeConfig::default()
        },
        seed: 1,
    };
    let forest = train_on_dataset(&dataset, &config).unwrap();
    let localize = LocalizeConfig {
        pixels: 2000,
        ..LocalizeConfig::default()
    };
    let estimates = localize_split(&forest, &dataset, Split::Test, &localize, 0).unwrap();
    let truth: Vec<_> = dataset.frames(Split::Test).map(|f| f.pose).collect();
    let results: Vec<_> = estimates.iter().flat_map(|s| s.frames.iter()).collect();
    assert_eq!(results.len(), truth.len());
    let errors: Vec<_> = results
        .iter()
        .zip(&truth)
        .map(|(e, t)| e.result.as_ref().ok().map(|p| frame_error(&p.pose, t)))
        .collect();
    let s = ErrorSummary::of_frames(&errors);
    let ms: f64 = results.iter().map(|r| r.localize_ms).sum::<f64>() / results.len() as f64;
    eprintln!(
        "{s:?}; train {:.1} s; {ms:.1} ms/frame",
        forest.info.train_seconds
    );
    assert!(
        20 * s.frames_without_estimate <= 7 * s.frames,
        "at most 35 % without estimate: {s:?}"
    );
    assert!(s.pct_5cm_5deg >= 60.0, "{s:?}");
    assert!(
        s.median_translation_m <= 0.05 && s.median_rotation_deg <= 2.0,
        "{s:?}"
    );
    let answered = (s.frames - s.frames_without_estimate) as f64;
    assert!(
        s.pct_10cm_5deg * s.frames as f64 >= 95.0 * answered,
        "accepted poses must be right: {s:?}"
    );
}
