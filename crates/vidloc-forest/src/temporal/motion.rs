//! The motion prior of the temporal model: how far and how much a camera moves between frames.
//!
//! Learned from the training walks' ground truth, so nothing is tuned on the test split: the
//! root mean square of the per-frame translation (metres) and rotation (degrees) steps. The
//! cost of moving `d` metres and `θ` degrees over `g` frames is
//! `½ (d / (g·σ_t))² + ½ (θ / (g·σ_r))²`, a Gaussian on the mean speed over the gap: a jump to
//! the twin room 8.5 m away costs thousands where a walking step costs about one.

use vidloc_geometry::{CamToWorld, rotation_error_deg, translation_error};

/// Per-frame step scales (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MotionPrior {
    /// Root mean square translation per frame, metres.
    pub translation_m: f64,
    /// Root mean square rotation per frame, degrees.
    pub rotation_deg: f64,
}

/// Smallest scales (a still camera in training does not make every motion infinitely costly).
const MIN_TRANSLATION_M: f64 = 1e-3;
const MIN_ROTATION_DEG: f64 = 0.1;

impl MotionPrior {
    /// The scales of the consecutive frames of `walks` (each a sequence's poses in frame order);
    /// `None` when no walk has two frames.
    pub fn learn<'a>(walks: impl IntoIterator<Item = &'a [CamToWorld]>) -> Option<MotionPrior> {
        let (mut n, mut t2, mut r2) = (0usize, 0.0, 0.0);
        for walk in walks {
            for pair in walk.windows(2) {
                let (d, a) = step(&pair[0], &pair[1]);
                n += 1;
                t2 += d * d;
                r2 += a * a;
            }
        }
        (n > 0).then(|| MotionPrior {
            translation_m: (t2 / n as f64).sqrt().max(MIN_TRANSLATION_M),
            rotation_deg: (r2 / n as f64).sqrt().max(MIN_ROTATION_DEG),
        })
    }

    /// Negative log-likelihood (up to a constant) of moving from `a` to `b` in `frames` frames.
    pub fn cost(&self, a: &CamToWorld, b: &CamToWorld, frames: usize) -> f64 {
        let g = frames.max(1) as f64;
        let (d, r) = step(a, b);
        0.5 * (d / (g * self.translation_m)).powi(2) + 0.5 * (r / (g * self.rotation_deg)).powi(2)
    }
}

fn step(a: &CamToWorld, b: &CamToWorld) -> (f64, f64) {
    (
        translation_error(a.0.translation, b.0.translation),
        rotation_error_deg(a.0.rotation, b.0.rotation),
    )
}

#[cfg(test)]
mod tests {
    use vidloc_geometry::{Pose, Quat};

    use super::*;

    fn at(x: f64, yaw_deg: f64) -> CamToWorld {
        CamToWorld(Pose::new(
            Quat::from_axis_angle([0.0, 0.0, 1.0], yaw_deg.to_radians()).unwrap(),
            [x, 0.0, 1.5],
        ))
    }

    #[test]
    fn learns_the_rms_steps_and_scales_the_cost_with_the_gap() {
        let walk = [at(0.0, 0.0), at(0.1, 2.0), at(0.4, 4.0)];
        let prior = MotionPrior::learn([&walk[..]]).unwrap();
        assert!((prior.translation_m - (0.05f64).sqrt()).abs() < 1e-9, "{prior:?}");
        assert!((prior.rotation_deg - 2.0).abs() < 1e-6, "{prior:?}");
        // One step of σ_t and σ_r costs 1; the same motion over two frames a quarter.
        let (a, b) = (at(0.0, 0.0), at(prior.translation_m, 2.0));
        assert!((prior.cost(&a, &b, 1) - 1.0).abs() < 1e-6);
        assert!((prior.cost(&a, &b, 2) - 0.25).abs() < 1e-6);
        assert!(MotionPrior::learn([&walk[..1]]).is_none());
    }
}
