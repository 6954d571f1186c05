//! The forest on a toy room: trees predict scene coordinates of unseen views, and the whole
//! pipeline relocalizes unseen views to a few centimetres.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_forest::{Forest, ForestConfig, LocalizeConfig, MeanShiftConfig, TrainingFrame, Tree, TreeConfig};
use vidloc_geometry::{ErrorSummary, frame_error, median};

fn small_config(trees: usize) -> ForestConfig {
    ForestConfig {
        trees,
        frames_per_tree: 60,
        pixels_per_frame: 600,
        tree: TreeConfig {
            max_depth: 14,
            features_per_node: 48,
            split_samples: 4096,
            min_samples_leaf: 4,
            max_offset_m: 0.3,
            mean_shift: MeanShiftConfig {
                bandwidth_m: 0.05,
                ..MeanShiftConfig::default()
            },
            ..TreeConfig::default()
        },
        seed: 42,
        ..ForestConfig::default()
    }
}

#[test]
fn a_tree_predicts_scene_coordinates_of_unseen_views() {
    let frames = common::training_frames(60, 1);
    let config = ForestConfig {
        pixels_per_frame: 1500,
        ..small_config(1)
    };
    let forest = Forest::train(frames.as_slice(), common::camera(), &config).unwrap();
    let tree = &forest.trees[0];
    assert!(tree.depth() >= 8, "a useful tree is deep: {}", tree.depth());
    let (errors, constant) = leaf_mode_errors(tree, &frames, 99);
    let within = errors.iter().filter(|e| **e < 0.1).count() as f64 / errors.len() as f64;
    // Predicting the room centre is off by metres; a 10 cm ball around a random wall point covers
    // well under 1 % of the walls.
    eprintln!(
        "leaf-mode error: median {:.3} m, {:.0} % within 10 cm",
        median(&errors),
        100.0 * within
    );
    assert!(
        median(&errors) < 0.3 && median(&constant) > 1.5,
        "median {:.3} m",
        median(&errors)
    );
    assert!(
        within > 0.2,
        "only {:.0} % of pixels within 10 cm",
        100.0 * within
    );
}

/// For pixels of 10 unseen views near training views (as test trajectories of a scene pass near
/// training ones): the distance from the true scene coordinate to the tree's nearest leaf mode,
/// and to the room centre.
fn leaf_mode_errors(tree: &Tree, frames: &[TrainingFrame], seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut errors, mut constant) = (Vec::new(), Vec::new());
    for _ in 0..10 {
        let near = &frames[rng.random_range(0..frames.len())].pose;
        let pose = common::perturbed(near, 0.05, 0.05, &mut rng);
        let (image, world) = common::render(&pose);
        for v in (0..common::HEIGHT).step_by(3) {
            for u in (0..common::WIDTH).step_by(3) {
                let modes = tree.predict(
                    &image,
                    common::camera().focal(),
                    u as u16,
                    v as u16,
                    image.depth(u, v),
                );
                let truth = world[v * common::WIDTH + u];
                let dist = |p: [f64; 3]| (0..3).map(|k| (p[k] - truth[k]).powi(2)).sum::<f64>().sqrt();
                errors.push(
                    modes
                        .iter()
                        .map(|m| dist(m.position.map(f64::from)))
                        .fold(f64::INFINITY, f64::min),
                );
                constant.push(dist([0.0; 3]));
            }
        }
    }
    (errors, constant)
}

#[test]
fn leaves_refilled_from_every_training_frame_cover_views_the_tree_was_not_grown_on() {
    // A tree grown on 8 of 60 frames; its leaves refilled from those 8, or from all 60.
    let frames = common::training_frames(60, 4);
    let own = ForestConfig {
        frames_per_tree: 8,
        pixels_per_frame: 1500,
        ..small_config(1)
    };
    let all = ForestConfig {
        refill_frames: 60,
        ..own.clone()
    };
    let within = |config: &ForestConfig| {
        let forest = Forest::train(frames.as_slice(), common::camera(), config).unwrap();
        let (errors, _) = leaf_mode_errors(&forest.trees[0], &frames, 5);
        errors.iter().filter(|e| **e < 0.05).count() as f64 / errors.len() as f64
    };
    let (own, all) = (within(&own), within(&all));
    eprintln!(
        "pixels within 5 cm: {:.1} % refilled from the tree's frames, {:.1} % from all",
        100.0 * own,
        100.0 * all
    );
    // Measured: 0.8 % and 3.9 %.
    assert!(
        all > 3.0 * own && all > 0.02,
        "own frames {own:.3}, all frames {all:.3}"
    );
}

#[test]
fn forest_relocalizes_unseen_views_to_centimetres() {
    let frames = common::training_frames(60, 2);
    let forest = Forest::train(frames.as_slice(), common::camera(), &small_config(3)).unwrap();
    let config = LocalizeConfig {
        pixels: 1500,
        ..LocalizeConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut errors = Vec::new();
    let mut missing = 0;
    for i in 0..12 {
        let pose = common::random_pose(&mut rng);
        let (image, _) = common::render(&pose);
        match forest.localize(&image, &common::camera(), &config, i) {
            Ok(est) => errors.push(frame_error(&est.pose, &pose)),
            Err(_) => missing += 1,
        }
    }
    let s = ErrorSummary::from_errors(&errors);
    eprintln!("{missing} without estimate, {s:?}");
    assert!(missing <= 1, "{missing} frames without estimate");
    assert!(
        s.median_translation_m < 0.05 && s.median_rotation_deg < 2.0,
        "{s:?}"
    );
}

#[test]
fn training_is_reproducible_from_the_seed() {
    let frames = common::training_frames(10, 3);
    let mut cfg = small_config(2);
    cfg.frames_per_tree = 6;
    cfg.pixels_per_frame = 200;
    let a = Forest::train(frames.as_slice(), common::camera(), &cfg).unwrap();
    let b = Forest::train(frames.as_slice(), common::camera(), &cfg).unwrap();
    assert_eq!(a.trees, b.trees);
    cfg.seed += 1;
    let c = Forest::train(frames.as_slice(), common::camera(), &cfg).unwrap();
    assert_ne!(a.trees, c.trees);
}
