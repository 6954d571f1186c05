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

/// Summary statistics over a set of frames, as relocalization papers report them.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorSummary {
    /// Frames with an estimate.
    pub frames: usize,
    /// Median translation error, metres.
    pub median_translation_m: f64,
    /// Mean translation error, metres.
    pub mean_translation_m: f64,
    /// Median rotation error, degrees.
    pub median_rotation_deg: f64,
    /// Mean rotation error, degrees.
    pub mean_rotation_deg: f64,
    /// Percentage of frames with error ≤ 5 cm and ≤ 5°.
    pub pct_5cm_5deg: f64,
    /// Percentage of frames with error ≤ 2 cm and ≤ 2°.
    pub pct_2cm_2deg: f64,
    /// Percentage of frames with error ≤ 10 cm and ≤ 5°.
    pub pct_10cm_5deg: f64,
}

impl ErrorSummary {
    /// Summarise per-frame errors. With no frames every statistic is `NaN` and `frames` is 0.
    pub fn from_errors(errors: &[FrameError]) -> ErrorSummary {
        let n = errors.len();
        let t: Vec<f64> = errors.iter().map(|e| e.translation_m).collect();
        let r: Vec<f64> = errors.iter().map(|e| e.rotation_deg).collect();
        let mean = |v: &[f64]| {
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let pct = |tm: f64, rd: f64| {
            if n == 0 {
                f64::NAN
            } else {
                pct_within(errors, tm, rd, n)
            }
        };
        ErrorSummary {
            frames: n,
            median_translation_m: median(&t),
            mean_translation_m: mean(&t),
            median_rotation_deg: median(&r),
            mean_rotation_deg: mean(&r),
            pct_5cm_5deg: pct(0.05, 5.0),
            pct_2cm_2deg: pct(0.02, 2.0),
            pct_10cm_5deg: pct(0.10, 5.0),
        }
    }
}
