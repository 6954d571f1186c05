//! Relative pose error (RPE): how well a method gets the *motion* between two frames right, the
//! metric odometry-minded users reach for (the absolute errors elsewhere say where each frame is).
//!
//! Definition, chosen to equal evo's `evo_rpe` (the reference implementation) so users can check
//! it: within one sequence, take the frames that have an estimate, in time order (evo associates
//! the estimate with the ground truth by timestamp, which drops the others), and pair frame k with
//! frame k + Δ for **every** k (evo's `--all_pairs`). For a pair (i, j) the error is
//! `E = (G_i⁻¹ G_j)⁻¹ (P_i⁻¹ P_j)` with G the ground-truth and P the estimated camera-to-world
//! poses; its translation error is ‖t(E)‖ (metres), its rotation error the angle of R(E) (degrees).
//! Pairs never cross a sequence boundary. Two deltas are reported:
//!
//! * **per frame**: Δ = 1 — `evo_rpe tum gt.txt est.txt --delta 1 --delta_unit f
//!   --pose_relation trans_part` (and `angle_deg`);
//! * **over 1 s**: Δ = the sequence's frame rate rounded (median frame interval), e.g. 5 frames at
//!   5 Hz — `evo_rpe tum gt.txt est.txt --delta 5 --delta_unit f --all_pairs` (evo has no time
//!   unit for the delta, so a second is expressed in frames).
//!
//! Statistics pool the pairs of every sequence: RMSE, median and mean of each error.

use vidloc_geometry::{CamToWorld, Pose};

use crate::{MethodResult, MetricsFile, SceneInfo, SequenceResult};

/// Summary statistics of one kind of relative pose error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RpeStats {
    /// Pairs over all sequences.
    pub pairs: usize,
    /// Root mean square translation error, metres.
    pub translation_rmse_m: f64,
    /// Median translation error, metres.
    pub translation_median_m: f64,
    /// Mean translation error, metres.
    pub translation_mean_m: f64,
    /// Root mean square rotation error, degrees.
    pub rotation_rmse_deg: f64,
    /// Median rotation error, degrees.
    pub rotation_median_deg: f64,
    /// Mean rotation error, degrees.
    pub rotation_mean_deg: f64,
}

/// A method's relative pose errors per frame and over one second (`None` where no sequence has
/// a pair at that delta).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RpeMetrics {
    /// Δ = 1 frame.
    pub per_frame: Option<RpeStats>,
    /// Δ = one second of frames.
    pub per_second: Option<RpeStats>,
    /// The Δ in frames used for "one second", per sequence (sequence name → frames).
    pub second_in_frames: std::collections::BTreeMap<String, usize>,
}

/// The translation (m) and rotation (°) error of one pair.
fn pair_error(g: (&CamToWorld, &CamToWorld), p: (&CamToWorld, &CamToWorld)) -> (f64, f64) {
    let rel = |a: &CamToWorld, b: &CamToWorld| -> Pose { a.0.inverse().compose(&b.0) };
    let e = rel(g.0, g.1).inverse().compose(&rel(p.0, p.1));
    let t = e.translation;
    (
        (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt(),
        e.rotation.angle_rad().to_degrees(),
    )
}

/// The errors of every pair (k, k + `delta`) of `seq`'s frames with an estimate.
pub fn sequence_pair_errors(seq: &SequenceResult, delta: usize) -> Vec<(f64, f64)> {
    let answered: Vec<(&CamToWorld, &CamToWorld)> = seq
        .frames
        .iter()
        .filter_map(|f| f.estimate.as_ref().map(|e| (&f.truth, e)))
        .collect();
    if delta == 0 {
        return Vec::new();
    }
    answered
        .iter()
        .zip(answered.iter().skip(delta))
        .map(|(a, b)| pair_error((a.0, b.0), (a.1, b.1)))
        .collect()
}

/// Frames per second of `seq`, rounded (at least 1): one over its median frame interval.
pub fn frames_per_second(seq: &SequenceResult) -> usize {
    let mut dt: Vec<f64> = seq
        .frames
        .windows(2)
        .map(|w| w[1].timestamp - w[0].timestamp)
        .filter(|d| *d > 0.0 && d.is_finite())
        .collect();
    if dt.is_empty() {
        return 1;
    }
    dt.sort_by(f64::total_cmp);
    ((1.0 / dt[dt.len() / 2]).round() as usize).max(1)
}

/// RMSE, median and mean of `values` (not empty).
fn stats(values: &mut [f64]) -> (f64, f64, f64) {
    let n = values.len() as f64;
    let rmse = (values.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let mean = values.iter().sum::<f64>() / n;
    values.sort_by(f64::total_cmp);
    let m = values.len() / 2;
    let median = if values.len() % 2 == 1 {
        values[m]
    } else {
        0.5 * (values[m - 1] + values[m])
    };
    (rmse, median, mean)
}

/// Pooled statistics of pair errors (`None` without pairs).
pub fn summarise(errors: &[(f64, f64)]) -> Option<RpeStats> {
    if errors.is_empty() {
        return None;
    }
    let (mut t, mut r): (Vec<f64>, Vec<f64>) = errors.iter().copied().unzip();
    let (translation_rmse_m, translation_median_m, translation_mean_m) = stats(&mut t);
    let (rotation_rmse_deg, rotation_median_deg, rotation_mean_deg) = stats(&mut r);
    Some(RpeStats {
        pairs: errors.len(),
        translation_rmse_m,
        translation_median_m,
        translation_mean_m,
        rotation_rmse_deg,
        rotation_median_deg,
        rotation_mean_deg,
    })
}

impl RpeMetrics {
    /// The relative pose errors of `result`, pairs within each sequence.
    pub fn of(result: &MethodResult) -> RpeMetrics {
        let per_frame: Vec<(f64, f64)> = result
            .sequences
            .iter()
            .flat_map(|s| sequence_pair_errors(s, 1))
            .collect();
        let second_in_frames: std::collections::BTreeMap<String, usize> = result
            .sequences
            .iter()
            .map(|s| (s.sequence.clone(), frames_per_second(s)))
            .collect();
        let per_second: Vec<(f64, f64)> = result
            .sequences
            .iter()
            .flat_map(|s| sequence_pair_errors(s, second_in_frames[&s.sequence]))
            .collect();
        RpeMetrics {
            per_frame: summarise(&per_frame),
            per_second: summarise(&per_second),
            second_in_frames,
        }
    }
}

/// The report's table of relative pose errors in `metrics`, one row per scene and method (the
/// methods in `columns` order): RMSE of the translation and rotation errors per frame and over
/// one second, with the pair counts.
pub fn rpe_markdown(metrics: &MetricsFile, scenes: &[SceneInfo], columns: &[String]) -> String {
    let mut md = String::from(
        "| Scene | Method | per frame: translation RMSE | rotation RMSE | pairs | over 1 s: translation RMSE | rotation RMSE | pairs |\n\
         |---|---|---:|---:|---:|---:|---:|---:|\n",
    );
    for info in scenes {
        let Some(methods) = metrics.rpe.get(&info.name) else {
            continue;
        };
        let unit = info.units.symbol();
        let cells = |s: &Option<RpeStats>| match s {
            Some(s) => format!(
                "{:.3} {unit} | {:.2}° | {}",
                s.translation_rmse_m, s.rotation_rmse_deg, s.pairs
            ),
            None => "– | – | 0".to_string(),
        };
        for name in columns {
            if let Some(r) = methods.get(name) {
                md += &format!(
                    "| {} | {name} | {} | {} |\n",
                    info.name,
                    cells(&r.per_frame),
                    cells(&r.per_second)
                );
            }
        }
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FrameResult;
    use vidloc_geometry::Quat;

    fn pose(yaw_deg: f64, t: [f64; 3]) -> CamToWorld {
        let q = Quat::from_axis_angle([0.0, 0.0, 1.0], yaw_deg.to_radians()).unwrap();
        CamToWorld(Pose::new(q, t))
    }

    fn seq(frames: Vec<(CamToWorld, Option<CamToWorld>)>) -> SequenceResult {
        SequenceResult {
            sequence: "s".into(),
            frames: frames
                .into_iter()
                .enumerate()
                .map(|(i, (truth, estimate))| FrameResult {
                    index: i,
                    timestamp: i as f64 * 0.2,
                    truth,
                    estimate,
                })
                .collect(),
        }
    }

    #[test]
    fn a_constant_offset_has_no_relative_error() {
        // The estimate is the truth moved by a fixed world transform: every relative motion is
        // right, although every absolute pose is wrong.
        let offset = pose(30.0, [1.0, -2.0, 0.5]);
        let s = seq((0..10)
            .map(|i| {
                let g = pose(i as f64 * 7.0, [i as f64 * 0.3, 0.1 * i as f64, 0.0]);
                (g, Some(CamToWorld(offset.0.compose(&g.0))))
            })
            .collect());
        for (t, r) in sequence_pair_errors(&s, 1)
            .into_iter()
            .chain(sequence_pair_errors(&s, 5))
        {
            assert!(t < 1e-9 && r < 1e-9, "{t} m, {r}°");
        }
    }

    #[test]
    fn a_wrong_step_is_measured_in_the_first_camera_frame() {
        // Truth moves 1 m along x; the estimate moves 1 m along x and 0.5 m along y and turns 10°.
        let s = seq(vec![
            (pose(0.0, [0.0; 3]), Some(pose(0.0, [0.0; 3]))),
            (pose(0.0, [1.0, 0.0, 0.0]), Some(pose(10.0, [1.0, 0.5, 0.0]))),
        ]);
        let e = sequence_pair_errors(&s, 1);
        assert_eq!(e.len(), 1);
        assert!(
            (e[0].0 - 0.5).abs() < 1e-12 && (e[0].1 - 10.0).abs() < 1e-9,
            "{e:?}"
        );
    }

    #[test]
    fn pairs_skip_frames_without_an_estimate_and_never_cross_sequences() {
        let g = |i: usize| pose(0.0, [i as f64, 0.0, 0.0]);
        let mut frames: Vec<_> = (0..12).map(|i| (g(i), Some(g(i)))).collect();
        frames[4].1 = None;
        let s = seq(frames);
        // 11 answered frames: 10 consecutive pairs, 6 pairs five apart (all pairs).
        assert_eq!(sequence_pair_errors(&s, 1).len(), 10);
        assert_eq!(sequence_pair_errors(&s, 5).len(), 6);
        assert_eq!(frames_per_second(&s), 5);
        let m = MethodResult {
            method: "m".into(),
            sequences: vec![
                s.clone(),
                SequenceResult {
                    sequence: "t".into(),
                    ..s
                },
            ],
        };
        let r = RpeMetrics::of(&m);
        assert_eq!(r.per_frame.unwrap().pairs, 20);
        assert_eq!(r.per_second.unwrap().pairs, 12);
    }

    #[test]
    fn statistics_of_known_values() {
        let s = summarise(&[(3.0, 1.0), (4.0, 2.0), (0.0, 3.0), (1.0, 6.0)]).unwrap();
        assert_eq!(s.pairs, 4);
        assert!((s.translation_rmse_m - (26.0f64 / 4.0).sqrt()).abs() < 1e-12);
        assert!((s.translation_median_m - 2.0).abs() < 1e-12);
        assert!((s.rotation_mean_deg - 3.0).abs() < 1e-12);
        assert!(summarise(&[]).is_none());
    }
}
