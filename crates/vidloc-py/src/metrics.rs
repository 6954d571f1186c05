//! `vidloc.metrics.pose_errors`: per-frame translation and rotation errors of estimates against
//! ground truth with vidloc's own definitions ([`frame_error`]: distance between camera centres;
//! `2·acos|⟨q1,q2⟩|` in degrees). A frame without an estimate has infinite errors, as the
//! evaluation counts it.

use vidloc_geometry::{CamToWorld, frame_error};

/// Why errors could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    #[error("{estimates} estimates for {truths} ground-truth poses; give one per frame")]
    Length { estimates: usize, truths: usize },
}

/// Translation (metres) and rotation (degrees) error per frame; `None` estimates give infinity.
pub fn pose_errors(
    estimates: &[Option<CamToWorld>],
    truth: &[CamToWorld],
) -> Result<(Vec<f64>, Vec<f64>), MetricsError> {
    if estimates.len() != truth.len() {
        return Err(MetricsError::Length {
            estimates: estimates.len(),
            truths: truth.len(),
        });
    }
    Ok(estimates
        .iter()
        .zip(truth)
        .map(|(e, t)| match e {
            Some(e) => {
                let err = frame_error(e, t);
                (err.translation_m, err.rotation_deg)
            }
            None => (f64::INFINITY, f64::INFINITY),
        })
        .unzip())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vidloc_geometry::{Pose, Quat};

    #[test]
    fn errors_are_the_frame_errors_and_missing_estimates_are_infinite() {
        let a = CamToWorld(Pose::IDENTITY);
        let b = CamToWorld(Pose::new(
            Quat::from_axis_angle([0.0, 0.0, 1.0], 10f64.to_radians()).unwrap(),
            [3.0, 4.0, 0.0],
        ));
        let (t, r) = pose_errors(&[Some(b), None], &[a, a]).unwrap();
        assert_eq!(t[0], 5.0);
        assert!((r[0] - 10.0).abs() < 1e-9, "{}", r[0]);
        assert_eq!((t[1], r[1]), (f64::INFINITY, f64::INFINITY));
        assert!(pose_errors(&[None], &[]).is_err());
    }
}
