//! The forest on real 7-Scenes frames (the 12-frame "stairs" sample): it decodes them with the
//! dataset's depth camera, relocalizes the frames it was trained on, and reports every test frame.

use std::path::Path;

use vidloc_data::{Dataset, Split};
use vidloc_forest::dataset::{localize_split, train_on_dataset};
use vidloc_forest::{ForestConfig, LocalizeConfig, TreeConfig};
use vidloc_geometry::{ErrorSummary, frame_error};

const FIXTURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/fixtures/7scenes-stairs-sample"
);

fn config() -> ForestConfig {
    ForestConfig {
        trees: 2,
        frames_per_tree: 6,
        pixels_per_frame: 3000,
        tree: TreeConfig {
            max_depth: 14,
            features_per_node: 32,
            ..TreeConfig::default()
        },
        seed: 1,
        ..ForestConfig::default()
    }
}

#[test]
fn relocalizes_its_training_frames_and_reports_every_test_frame() {
    let dataset = Dataset::open(Path::new(FIXTURE)).unwrap();
    let forest = train_on_dataset(&dataset, &config()).unwrap();
    assert_eq!(forest.info.camera.fx, 585.0);
    assert_eq!(forest.trees.len(), 2);
    let localize = LocalizeConfig {
        pixels: 2000,
        ..LocalizeConfig::default()
    };

    let train = localize_split(&forest, &dataset, Split::Train, &localize, 0).unwrap();
    let truth: Vec<_> = dataset.frames(Split::Train).map(|f| f.pose).collect();
    let estimates: Vec<_> = train.iter().flat_map(|s| s.frames.iter()).collect();
    assert_eq!(estimates.len(), truth.len());
    let errors: Vec<_> = estimates
        .iter()
        .zip(&truth)
        .filter_map(|(e, t)| e.result.as_ref().ok().map(|p| frame_error(&p.pose, t)))
        .collect();
    let s = ErrorSummary::from_errors(&errors);
    assert_eq!(errors.len(), truth.len(), "every training frame gets a pose");
    assert!(
        s.median_translation_m < 0.05 && s.median_rotation_deg < 2.0,
        "{s:?}"
    );

    // Test frames come from other sequences; whatever the outcome, each one is accounted for.
    let test = localize_split(&forest, &dataset, Split::Test, &localize, 0).unwrap();
    let names: Vec<_> = dataset
        .sequences(Split::Test)
        .map(|s| (s.name.clone(), s.frames.len()))
        .collect();
    let got: Vec<_> = test
        .iter()
        .map(|s| (s.sequence.clone(), s.frames.len()))
        .collect();
    assert_eq!(got, names);
    assert!(
        test.iter()
            .flat_map(|s| &s.frames)
            .all(|f| f.localize_ms > 0.0 && f.load_ms > 0.0)
    );
}
