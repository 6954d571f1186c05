//! The field's error metrics and their summaries.

use crate::quat::norm3;
use crate::{CamToWorld, Quat, Vec3};

/// Euclidean distance between two positions, in the units of the input (metres).
pub fn translation_error(a: Vec3, b: Vec3) -> f64 {
    norm3([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
}

/// Angle of the relative rotation between `a` and `b`, in degrees, in `[0, 180]`:
/// `2·acos(|⟨a, b⟩|)`. The absolute value makes `q` and `−q` equal (the double cover).
///
/// `⟨a, b⟩` is the scalar part of the relative rotation `a⁻¹ ⊗ b`, so the same angle is computed
/// here as `2·atan2(|vec(a⁻¹ ⊗ b)|, |⟨a, b⟩|)`: identical in exact arithmetic, but accurate near
/// 0° where `acos` loses half the digits (and never NaN, so no clamp is needed).
pub fn rotation_error_deg(a: Quat, b: Quat) -> f64 {
    let r = (a.inverse() * b).to_wxyz();
    let s = (r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt();
    (2.0 * s.atan2(r[0].abs())).to_degrees()
}

/// Translation (m) and rotation (°) error of one estimate.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameError {
    /// Distance between camera centres, metres.
    pub translation_m: f64,
    /// Relative rotation angle, degrees.
    pub rotation_deg: f64,
}

/// Error of an estimated camera pose against the ground truth.
pub fn frame_error(estimate: &CamToWorld, truth: &CamToWorld) -> FrameError {
    FrameError {
        translation_m: translation_error(estimate.position(), truth.position()),
        rotation_deg: rotation_error_deg(estimate.orientation(), truth.orientation()),
    }
}

/// Median of a slice (mean of the two middle values for even length); `NaN` when empty.
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Percentage of `of_frames` frames whose error is within `max_translation_m` and
/// `max_rotation_deg`, counting the frames in `errors` as the only possible hits. Pass
/// `errors.len()` for the share of estimated frames, or the number of test frames so that a
/// frame without an estimate counts as a miss. 0 when `of_frames` is 0.
pub fn pct_within(
    errors: &[FrameError],
    max_translation_m: f64,
    max_rotation_deg: f64,
    of_frames: usize,
) -> f64 {
    if of_frames == 0 {
        return 0.0;
    }
    let hits = errors
        .iter()
        .filter(|e| e.translation_m <= max_translation_m && e.rotation_deg <= max_rotation_deg)
        .count();
    100.0 * hits as f64 / of_frames as f64
}

/// Summary statistics over the test frames of a method, as relocalization papers report them
/// (ACE, DSAC*): a frame **without an estimate counts as a failure with infinite error**. The
/// median and the "within" shares are over all frames; the means, which an infinite error would
/// make meaningless, and a conditional median are over the answered frames only and are named so.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorSummary {
    /// All frames, with or without an estimate.
    pub frames: usize,
    /// Frames without an estimate.
    pub frames_without_estimate: usize,
    /// Median translation error over all frames (missing = +∞), metres; `NaN` without frames.
    pub median_translation_m: f64,
    /// Median rotation error over all frames (missing = +∞), degrees.
    pub median_rotation_deg: f64,
    /// Percentage of all frames with an estimate within 5 cm and 5°.
    pub pct_5cm_5deg: f64,
    /// Percentage of all frames with an estimate within 2 cm and 2°.
    pub pct_2cm_2deg: f64,
    /// Percentage of all frames with an estimate within 10 cm and 5°.
    pub pct_10cm_5deg: f64,
    /// Conditional median translation error, over the answered frames only, metres.
    pub answered_median_translation_m: f64,
    /// Conditional median rotation error, over the answered frames only, degrees.
    pub answered_median_rotation_deg: f64,
    /// Mean translation error over the answered frames, metres.
    pub answered_mean_translation_m: f64,
    /// Mean rotation error over the answered frames, degrees.
    pub answered_mean_rotation_deg: f64,
}

impl ErrorSummary {
    /// Summarise the frames of a method: `None` is a frame without an estimate. Statistics of
    /// an empty set are `NaN` (the percentages 0 when there are no frames at all).
    pub fn of_frames(frames: &[Option<FrameError>]) -> ErrorSummary {
        let answered: Vec<FrameError> = frames.iter().flatten().copied().collect();
        let all = |f: fn(&FrameError) -> f64| -> Vec<f64> {
            frames
                .iter()
                .map(|e| e.as_ref().map_or(f64::INFINITY, f))
                .collect()
        };
        let t: Vec<f64> = answered.iter().map(|e| e.translation_m).collect();
        let r: Vec<f64> = answered.iter().map(|e| e.rotation_deg).collect();
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let n = frames.len();
        ErrorSummary {
            frames: n,
            frames_without_estimate: n - answered.len(),
            median_translation_m: median(&all(|e| e.translation_m)),
            median_rotation_deg: median(&all(|e| e.rotation_deg)),
            pct_5cm_5deg: pct_within(&answered, 0.05, 5.0, n),
            pct_2cm_2deg: pct_within(&answered, 0.02, 2.0, n),
            pct_10cm_5deg: pct_within(&answered, 0.10, 5.0, n),
            answered_median_translation_m: median(&t),
            answered_median_rotation_deg: median(&r),
            answered_mean_translation_m: mean(&t),
            answered_mean_rotation_deg: mean(&r),
        }
    }

    /// Summarise frames that all have an estimate (then the all-frames and the answered-frames
    /// statistics agree).
    pub fn from_errors(errors: &[FrameError]) -> ErrorSummary {
        let frames: Vec<Option<FrameError>> = errors.iter().copied().map(Some).collect();
        ErrorSummary::of_frames(&frames)
    }

    /// Share of frames without an estimate, in `[0, 1]` (0 without frames).
    pub fn fraction_without_estimate(&self) -> f64 {
        if self.frames == 0 {
            0.0
        } else {
            self.frames_without_estimate as f64 / self.frames as f64
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn e(t: f64, r: f64) -> Option<FrameError> {
        Some(FrameError {
            translation_m: t,
            rotation_deg: r,
        })
    }

    #[test]
    fn missing_frames_count_as_infinite_error_in_the_median() {
        // Errors 0.01, 0.03, 0.04 m (1°, 3°, 6°) and two frames without an estimate. Sorted over
        // all five frames: 0.01, 0.03, 0.04, ∞, ∞ -> median 0.04 m, 6°. Over the three answered
        // frames: 0.03 m, 3°. Within 5 cm/5°: 2 of 5 frames = 40 %; within 2 cm/2°: 1 of 5.
        let s = ErrorSummary::of_frames(&[e(0.03, 3.0), None, e(0.01, 1.0), None, e(0.04, 6.0)]);
        assert_eq!(s.frames, 5);
        assert_eq!(s.frames_without_estimate, 2);
        assert_eq!(s.median_translation_m, 0.04);
        assert_eq!(s.median_rotation_deg, 6.0);
        assert_eq!(s.answered_median_translation_m, 0.03);
        assert_eq!(s.answered_median_rotation_deg, 3.0);
        assert!((s.pct_5cm_5deg - 40.0).abs() < 1e-12);
        assert!((s.pct_2cm_2deg - 20.0).abs() < 1e-12);
        assert!((s.pct_10cm_5deg - 40.0).abs() < 1e-12);
        assert!((s.answered_mean_translation_m - 0.08 / 3.0).abs() < 1e-12);
        assert!((s.fraction_without_estimate() - 0.4).abs() < 1e-12);
    }

    #[test]
    fn half_or_more_missing_makes_the_median_infinite() {
        // 0.02, ∞, ∞ -> median ∞; 0.02, 0.06, ∞, ∞ -> (0.06 + ∞) / 2 = ∞.
        let s = ErrorSummary::of_frames(&[e(0.02, 1.0), None, None]);
        assert_eq!(s.median_translation_m, f64::INFINITY);
        assert_eq!(s.answered_median_translation_m, 0.02);
        let s = ErrorSummary::of_frames(&[e(0.02, 1.0), e(0.06, 2.0), None, None]);
        assert_eq!(s.median_translation_m, f64::INFINITY);
        assert!((s.answered_median_translation_m - 0.04).abs() < 1e-12);
        assert!((s.pct_5cm_5deg - 25.0).abs() < 1e-12);
    }

    #[test]
    fn all_answered_agrees_with_the_conditional_statistics_and_empty_is_nan() {
        let s = ErrorSummary::from_errors(&[
            FrameError {
                translation_m: 0.1,
                rotation_deg: 4.0,
            },
            FrameError {
                translation_m: 0.3,
                rotation_deg: 2.0,
            },
        ]);
        assert!((s.median_translation_m - 0.2).abs() < 1e-12);
        assert_eq!(s.median_translation_m, s.answered_median_translation_m);
        assert_eq!(s.frames_without_estimate, 0);
        let none = ErrorSummary::of_frames(&[None]);
        assert_eq!(none.median_translation_m, f64::INFINITY);
        assert!(none.answered_median_translation_m.is_nan());
        assert_eq!(none.pct_5cm_5deg, 0.0);
        let empty = ErrorSummary::of_frames(&[]);
        assert!(empty.median_translation_m.is_nan() && empty.frames == 0);
        assert_eq!(empty.fraction_without_estimate(), 0.0);
    }
}
