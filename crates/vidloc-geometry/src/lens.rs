//! The distortion models, with OpenCV's formulas, on normalized image coordinates
//! (`x = (u − cx) / fx`, `y = (v − cy) / fy`).
//!
//! * **Radial-tangential** (OpenCV's standard model; COLMAP's `SIMPLE_RADIAL`, `RADIAL`, `OPENCV`,
//!   `FULL_OPENCV`): with `r² = x² + y²`,
//!   `x_d = x·(1 + k1 r² + k2 r⁴ + k3 r⁶)/(1 + k4 r² + k5 r⁴ + k6 r⁶) + 2 p1 x y + p2 (r² + 2x²)`,
//!   `y_d = y·(…)/(…) + p1 (r² + 2y²) + 2 p2 x y` (`cv2.projectPoints`).
//! * **Fisheye** (Kannala–Brandt, `cv2.fisheye`; COLMAP's `OPENCV_FISHEYE`, and its
//!   `SIMPLE_RADIAL_FISHEYE` / `RADIAL_FISHEYE`, which are this model with trailing zeros): with
//!   `θ = atan r`, `θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸)`, `x_d = x θ_d / r`.
//!
//! Undistortion has no closed form: [`Distortion::undistort`] iterates as OpenCV does (the fixed
//! point of `cv2.undistortPoints`, Newton on `θ` as `cv2.fisheye.undistortPoints`) until the
//! point stops moving; [`Distortion::undistort_iterations`] runs a given number of iterations
//! (`cv2.undistortPoints` runs 5 by default).

use std::fmt;

/// Iterations of [`Distortion::undistort`] at most.
const MAX_ITERATIONS: usize = 200;
/// Below this step (normalized units, or radians of `θ`) the iteration has converged.
const STEP_TOLERANCE: f64 = 1e-15;
/// A converged undistortion must distort back to its input within this.
const ROUND_TRIP_TOLERANCE: f64 = 1e-9;

/// The lens distortion of a camera; `None` where a model has no distortion (`PINHOLE`,
/// `SIMPLE_PINHOLE`, or every coefficient zero: see [`Distortion::nonzero`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "model")]
pub enum Distortion {
    /// COLMAP `SIMPLE_RADIAL` (`f cx cy k`): OpenCV's `k1 = k`.
    #[serde(rename = "SIMPLE_RADIAL")]
    SimpleRadial { k: f64 },
    /// COLMAP `RADIAL` (`f cx cy k1 k2`).
    #[serde(rename = "RADIAL")]
    Radial { k1: f64, k2: f64 },
    /// COLMAP `OPENCV` (`fx fy cx cy k1 k2 p1 p2`, `k3 = 0`) and nerfstudio's `OPENCV`
    /// (`k1 k2 k3 p1 p2`): OpenCV's five-coefficient model.
    #[serde(rename = "OPENCV")]
    OpenCv {
        k1: f64,
        k2: f64,
        p1: f64,
        p2: f64,
        k3: f64,
    },
    /// COLMAP `FULL_OPENCV` (`fx fy cx cy k1 k2 p1 p2 k3 k4 k5 k6`): OpenCV's rational model.
    #[serde(rename = "FULL_OPENCV")]
    FullOpenCv {
        k1: f64,
        k2: f64,
        p1: f64,
        p2: f64,
        k3: f64,
        k4: f64,
        k5: f64,
        k6: f64,
    },
    /// `OPENCV_FISHEYE` (`fx fy cx cy k1 k2 k3 k4`), nerfstudio's `OPENCV_FISHEYE`, instant-ngp's
    /// `is_fisheye`.
    #[serde(rename = "OPENCV_FISHEYE")]
    Fisheye { k1: f64, k2: f64, k3: f64, k4: f64 },
}

/// The names of OpenCV's `distCoeffs` of the rational model, in its order.
const RATIONAL_NAMES: [&str; 8] = ["k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"];

impl Distortion {
    /// OpenCV's rational model (COLMAP `FULL_OPENCV`) from its `distCoeffs` in OpenCV's order,
    /// `k1 k2 p1 p2 k3 k4 k5 k6`.
    pub fn full_opencv(c: [f64; 8]) -> Distortion {
        let [k1, k2, p1, p2, k3, k4, k5, k6] = c;
        Distortion::FullOpenCv {
            k1,
            k2,
            p1,
            p2,
            k3,
            k4,
            k5,
            k6,
        }
    }

    /// COLMAP's / nerfstudio's name of the model.
    pub fn model_name(&self) -> &'static str {
        match self {
            Distortion::SimpleRadial { .. } => "SIMPLE_RADIAL",
            Distortion::Radial { .. } => "RADIAL",
            Distortion::OpenCv { .. } => "OPENCV",
            Distortion::FullOpenCv { .. } => "FULL_OPENCV",
            Distortion::Fisheye { .. } => "OPENCV_FISHEYE",
        }
    }

    /// The coefficients by name, in the order the model's files write them.
    pub fn coefficients(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Distortion::SimpleRadial { k } => vec![("k", k)],
            Distortion::Radial { k1, k2 } => vec![("k1", k1), ("k2", k2)],
            Distortion::OpenCv { k1, k2, p1, p2, k3 } => {
                let mut c = vec![("k1", k1), ("k2", k2), ("p1", p1), ("p2", p2)];
                if k3 != 0.0 {
                    c.push(("k3", k3));
                }
                c
            }
            Distortion::FullOpenCv { .. } => {
                let c = self.radial_tangential().unwrap_or_default(); // `Some` for this model
                RATIONAL_NAMES.into_iter().zip(c).collect()
            }
            Distortion::Fisheye { k1, k2, k3, k4 } => vec![("k1", k1), ("k2", k2), ("k3", k3), ("k4", k4)],
        }
    }

    /// `self`, or `None` when every coefficient is zero (a pinhole camera written with a
    /// distortion model): such frames are decoded exactly as pinhole frames are.
    pub fn nonzero(self) -> Option<Distortion> {
        self.coefficients().iter().any(|(_, v)| *v != 0.0).then_some(self)
    }

    /// Whether every coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.coefficients().iter().all(|(_, v)| v.is_finite())
    }

    /// OpenCV's `distCoeffs` of a radial-tangential model: `k1 k2 p1 p2 k3 k4 k5 k6`.
    fn radial_tangential(&self) -> Option<[f64; 8]> {
        Some(match *self {
            Distortion::SimpleRadial { k } => [k, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            Distortion::Radial { k1, k2 } => [k1, k2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            Distortion::OpenCv { k1, k2, p1, p2, k3 } => [k1, k2, p1, p2, k3, 0.0, 0.0, 0.0],
            Distortion::FullOpenCv {
                k1,
                k2,
                p1,
                p2,
                k3,
                k4,
                k5,
                k6,
            } => [k1, k2, p1, p2, k3, k4, k5, k6],
            Distortion::Fisheye { .. } => return None,
        })
    }

    /// The distorted position of the normalized point `p` (`cv2.projectPoints`,
    /// `cv2.fisheye.distortPoints`).
    pub fn distort(&self, p: [f64; 2]) -> [f64; 2] {
        let [x, y] = p;
        match *self {
            Distortion::Fisheye { k1, k2, k3, k4 } => {
                let r = x.hypot(y);
                if r <= 1e-8 {
                    return p;
                }
                let theta = r.atan();
                let t2 = theta * theta;
                let theta_d = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
                let scale = theta_d / r;
                [x * scale, y * scale]
            }
            _ => {
                let k = self.radial_tangential().unwrap_or([0.0; 8]);
                let r2 = x * x + y * y;
                let radial = (1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4])))
                    / (1.0 + r2 * (k[5] + r2 * (k[6] + r2 * k[7])));
                [
                    x * radial + 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x),
                    y * radial + k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y,
                ]
            }
        }
    }

    /// The undistorted normalized point whose distortion is `p`, iterated until it stops moving;
    /// `None` where the iteration fails (OpenCV gives up there too: a negative radial factor, a
    /// fisheye angle that flips sign) or does not come back to `p` (far outside the calibrated
    /// field of view).
    pub fn undistort(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let out = match *self {
            Distortion::Fisheye { .. } => self.undistort_fisheye(p, MAX_ITERATIONS, true)?,
            _ => self.undistort_radial_tangential(p, MAX_ITERATIONS, true)?,
        };
        let back = self.distort(out);
        let error = (back[0] - p[0]).hypot(back[1] - p[1]);
        (error <= ROUND_TRIP_TOLERANCE).then_some(out)
    }

    /// Exactly `iterations` iterations of OpenCV's undistortion, as `cv2.undistortPoints` with
    /// criteria `COUNT` (its default is 5) runs them: where an iteration would use a negative
    /// radial factor, the distorted point itself (as OpenCV). For the fisheye model, at most
    /// `iterations` Newton steps on `θ` (the centre maps to itself).
    pub fn undistort_iterations(&self, p: [f64; 2], iterations: usize) -> [f64; 2] {
        match *self {
            Distortion::Fisheye { .. } => self.undistort_fisheye(p, iterations, false).unwrap_or(p),
            _ => self
                .undistort_radial_tangential(p, iterations, false)
                .unwrap_or(p),
        }
    }

    /// OpenCV's fixed-point iteration (`cvUndistortPointsInternal`).
    fn undistort_radial_tangential(
        &self,
        p: [f64; 2],
        iterations: usize,
        converge: bool,
    ) -> Option<[f64; 2]> {
        let k = self.radial_tangential()?;
        let [x0, y0] = p;
        let (mut x, mut y) = (x0, y0);
        for _ in 0..iterations {
            let r2 = x * x + y * y;
            let icdist =
                (1.0 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]))) / (1.0 + r2 * (k[0] + r2 * (k[1] + r2 * k[4])));
            if icdist < 0.0 {
                return None;
            }
            let dx = 2.0 * k[2] * x * y + k[3] * (r2 + 2.0 * x * x);
            let dy = k[2] * (r2 + 2.0 * y * y) + 2.0 * k[3] * x * y;
            let (nx, ny) = ((x0 - dx) * icdist, (y0 - dy) * icdist);
            let step = (nx - x).abs().max((ny - y).abs());
            (x, y) = (nx, ny);
            if converge && step <= STEP_TOLERANCE {
                break;
            }
        }
        Some([x, y])
    }

    /// Newton on `θ` (`cv2.fisheye.undistortPoints`), `θ_d` clamped to ±π/2 as OpenCV does.
    fn undistort_fisheye(&self, p: [f64; 2], iterations: usize, converge: bool) -> Option<[f64; 2]> {
        let Distortion::Fisheye { k1, k2, k3, k4 } = *self else {
            return None;
        };
        let theta_d = p[0]
            .hypot(p[1])
            .clamp(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        if theta_d <= 1e-15 {
            return Some(p);
        }
        let mut theta = theta_d;
        for _ in 0..iterations {
            let t2 = theta * theta;
            let (t4, t6, t8) = (t2 * t2, t2 * t2 * t2, t2 * t2 * t2 * t2);
            let fix = (theta * (1.0 + k1 * t2 + k2 * t4 + k3 * t6 + k4 * t8) - theta_d)
                / (1.0 + 3.0 * k1 * t2 + 5.0 * k2 * t4 + 7.0 * k3 * t6 + 9.0 * k4 * t8);
            theta -= fix;
            if converge && fix.abs() <= STEP_TOLERANCE {
                break;
            }
        }
        if theta < 0.0 || !theta.is_finite() {
            return None;
        }
        let scale = theta.tan() / theta_d;
        Some([p[0] * scale, p[1] * scale])
    }
}

impl fmt::Display for Distortion {
    /// `OPENCV k1 -0.28 k2 0.07 p1 0.0012 p2 -0.0009`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.model_name())?;
        for (name, v) in self.coefficients() {
            write!(f, " {name} {v}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn undistort_inverts_distort() {
        let models = [
            Distortion::OpenCv {
                k1: -0.3,
                k2: 0.1,
                p1: 0.001,
                p2: -0.002,
                k3: 0.01,
            },
            Distortion::Fisheye {
                k1: 0.1,
                k2: -0.02,
                k3: 0.003,
                k4: 0.0,
            },
        ];
        for d in models {
            for p in [[0.0, 0.0], [0.3, -0.2], [-0.5, 0.4]] {
                let u = d.undistort(d.distort(p)).unwrap();
                assert!(
                    (u[0] - p[0]).abs() < 1e-12 && (u[1] - p[1]).abs() < 1e-12,
                    "{d}: {p:?} → {u:?}"
                );
            }
        }
    }

    #[test]
    fn zero_coefficients_are_no_distortion() {
        assert_eq!(Distortion::Radial { k1: 0.0, k2: 0.0 }.nonzero(), None);
        let d = Distortion::SimpleRadial { k: 0.1 };
        assert_eq!(d.nonzero(), Some(d));
        assert_eq!(d.to_string(), "SIMPLE_RADIAL k 0.1");
    }
}
