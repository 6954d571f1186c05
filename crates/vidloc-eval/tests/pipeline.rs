//! The evaluation protocol on the real 7-Scenes sample with toy models whose errors are known.

use vidloc_data::{Dataset, Sequence, Split};
use vidloc_eval::bayesian::{McEstimate, aggregate_samples};
use vidloc_eval::pipeline::{
    McSampler, PoseRegressor, bayesian, regress, smoothing_baseline, window_lengths,
};
use vidloc_eval::smoothing::default_lambda_grid;
use vidloc_eval::{MethodMetrics, scene_info, write_summary};
use vidloc_geometry::{CamToWorld, Pose};

fn stairs() -> Dataset {
    let root = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample"
    );
    Dataset::open(std::path::Path::new(root)).unwrap()
}

fn shifted(p: &CamToWorld, dx: f64) -> CamToWorld {
    let t = p.position();
    CamToWorld(Pose::new(p.orientation(), [t[0] + dx, t[1], t[2]]))
}

/// Off by 1/T metres along x with clips of T frames (1 m without a window).
struct Toy;
impl PoseRegressor for Toy {
    fn predict(
        &self,
        seq: &Sequence,
        window: Option<usize>,
    ) -> Result<Vec<CamToWorld>, vidloc_eval::EvalError> {
        let dx = 1.0 / window.unwrap_or(1) as f64;
        Ok(seq.frames.iter().map(|f| shifted(&f.pose, dx)).collect())
    }
}
/// Samples at ±0.2 m around the truth.
impl McSampler for Toy {
    fn mc_dropout(
        &self,
        seq: &Sequence,
        n: usize,
        _: u64,
    ) -> Result<Vec<McEstimate>, vidloc_eval::EvalError> {
        Ok(seq
            .frames
            .iter()
            .map(|f| {
                let s: Vec<_> = (0..n)
                    .map(|k| shifted(&f.pose, if k % 2 == 0 { 0.2 } else { -0.2 }))
                    .collect();
                aggregate_samples(&s).unwrap()
            })
            .collect())
    }
}

#[test]
fn window_study_skips_long_windows_and_keeps_the_frame_set() {
    let ds = stairs();
    let mut seen = Vec::new();
    let (rows, notes) = window_lengths(&Toy, &ds, &[1, 2, 3, 5], |t| seen.push(t)).unwrap();
    assert_eq!(seen, vec![1, 2, 3]);
    assert_eq!(
        notes,
        vec!["window length 5 skipped: the shortest test sequence has 3 frames".to_string()]
    );
    let medians: Vec<f64> = rows
        .iter()
        .map(|r| r.metrics.median_translation_m.unwrap())
        .collect();
    for (m, want) in medians.iter().zip([1.0, 0.5, 1.0 / 3.0]) {
        assert!((m - want).abs() < 1e-9);
    }
    assert!(rows.iter().all(|r| r.metrics.frames == 6));
}

#[test]
fn bayesian_and_smoothing_and_summary_files() {
    let ds = stairs();
    let (b, spread) = bayesian("Bayesian PoseNet", &Toy, &ds, 4, 0).unwrap();
    assert!(MethodMetrics::of(&b).median_translation_m.unwrap() < 1e-9);
    assert!((spread[0].1[0].translation_var[0] - 0.04).abs() < 1e-9);
    let posenet = regress("PoseNet", &Toy, &ds, Split::Test, None).unwrap();
    let train = regress("PoseNet", &Toy, &ds, Split::Train, None).unwrap();
    let (smooth, search) =
        smoothing_baseline("Smoothing", &posenet, &train.sequences, &default_lambda_grid()).unwrap();
    assert_eq!(search.frames, 6);
    // λ → 0 interpolates the raw predictions (1 m off); the choice is never worse than that on
    // the selection frames, and a constant offset is not noise: smoothing cannot remove it.
    assert!((search.median_translation_m[0] - 1.0).abs() < 1e-6);
    let smoothed = MethodMetrics::of(&smooth).median_translation_m.unwrap();
    assert!(smoothed > 0.5, "{smoothed}");
    let dir = tempfile::tempdir().unwrap();
    let methods = vec![
        "PoseNet".to_string(),
        "Bayesian PoseNet".into(),
        "Smoothing".into(),
    ];
    let (metrics, table) = write_summary(
        dir.path(),
        &[(scene_info(&ds), vec![posenet, b, smooth])],
        &methods,
    )
    .unwrap();
    assert_eq!(metrics.scenes[&ds.name].len(), 3);
    assert!(
        table.contains("| 1.00m, 0.0° | 0.00m, 0.0° | 1.00m, 0.0° |"),
        "{table}"
    );
    assert!(dir.path().join("metrics.json").is_file() && dir.path().join("table.md").is_file());
}
