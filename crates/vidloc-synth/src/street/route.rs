//! The car's drive around the block: a rectangle with rounded corners (the lane the car keeps),
//! a speed that slows for the corners, a slow weave within the lane, and the body's small pitch
//! and roll. Everything is a function of time, so images, INS samples and VO motions are all
//! taken from one continuous motion.

use serde::Serialize;
use vidloc_geometry::{CamToWorld, Vec3};

use crate::camera::camera_pose;

/// A closed path: a `width × height` rectangle from `(x0, y0)` with corners rounded to `radius`,
/// driven counter-clockwise from the start of its bottom side.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Loop {
    pub x0: f64,
    pub y0: f64,
    pub width: f64,
    pub height: f64,
    pub radius: f64,
}

impl Loop {
    fn straights(&self) -> [f64; 2] {
        [self.width - 2.0 * self.radius, self.height - 2.0 * self.radius]
    }

    fn arc_len(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 * self.radius
    }

    /// Length of one lap, metres.
    pub fn perimeter(&self) -> f64 {
        let [a, b] = self.straights();
        2.0 * (a + b) + 4.0 * self.arc_len()
    }

    /// Point, unit tangent and curvature at arc length `s` (any real; wraps around).
    pub fn at(&self, s: f64) -> ([f64; 2], [f64; 2], f64) {
        let s = s.rem_euclid(self.perimeter());
        let [a, b] = self.straights();
        let r = self.radius;
        let (x0, y0, x1, y1) = (self.x0, self.y0, self.x0 + self.width, self.y0 + self.height);
        // Sides in driving order: start point, direction, length; each followed by a quarter arc.
        let sides = [
            ([x0 + r, y0], [1.0, 0.0], a),
            ([x1, y0 + r], [0.0, 1.0], b),
            ([x1 - r, y1], [-1.0, 0.0], a),
            ([x0, y1 - r], [0.0, -1.0], b),
        ];
        let mut rest = s;
        for (k, (p, d, len)) in sides.iter().enumerate() {
            if rest <= *len {
                return ([p[0] + d[0] * rest, p[1] + d[1] * rest], *d, 0.0);
            }
            rest -= len;
            if rest <= self.arc_len() || k == 3 {
                // Turning left around the centre one radius to the left of the side's end.
                let end = [p[0] + d[0] * len, p[1] + d[1] * len];
                let centre = [end[0] - d[1] * r, end[1] + d[0] * r];
                let phi = rest.min(self.arc_len()) / r;
                let start_angle = (end[1] - centre[1]).atan2(end[0] - centre[0]);
                let ang = start_angle + phi;
                let point = [centre[0] + r * ang.cos(), centre[1] + r * ang.sin()];
                return (point, [-ang.sin(), ang.cos()], 1.0 / r);
            }
            rest -= self.arc_len();
        }
        unreachable!("the last arc takes the rest of the lap")
    }

    /// Distance along the path from `s` to the nearest corner arc (0 on an arc).
    pub fn distance_to_corner(&self, s: f64) -> f64 {
        let s = s.rem_euclid(self.perimeter());
        let [a, b] = self.straights();
        let arc = self.arc_len();
        // Arc intervals along the lap.
        let mut starts = Vec::with_capacity(4);
        let mut pos = 0.0;
        for len in [a, b, a, b] {
            pos += len;
            starts.push((pos, pos + arc));
            pos += arc;
        }
        let p = self.perimeter();
        starts
            .iter()
            .map(|&(lo, hi)| {
                if (lo..=hi).contains(&s) {
                    0.0
                } else {
                    let d = |x: f64| (x - s).rem_euclid(p).min((s - x).rem_euclid(p));
                    d(lo).min(d(hi))
                }
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// How one traversal drives the loop (drawn per traversal).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Driving {
    /// Speed on the straights and in the corners, m/s (kept within 5–15 m/s).
    pub cruise_mps: f64,
    pub corner_mps: f64,
    /// Lateral weave within the lane: amplitude (m), wavelength (m) and phase (rad).
    pub weave_m: f64,
    pub weave_wavelength_m: f64,
    pub weave_phase: f64,
    /// Amplitude (rad) of the pitch from road undulation.
    pub pitch_rad: f64,
    /// Where along the lap (metres from the loop's start) the car is at t = 0: traversals start
    /// at different places, so every stretch of road is somewhere in the middle of some
    /// traversal (a held-out tail of every traversal is not the same stretch each time).
    pub start_m: f64,
}

/// Height of the camera above the road, metres.
pub const CAMERA_HEIGHT_M: f64 = 1.6;
/// Distance before a corner over which the car brakes, metres.
const BRAKING_M: f64 = 30.0;
/// Time step of the speed integration, seconds.
const DT: f64 = 1e-3;

/// One traversal's motion, sampled every millisecond from `t_min`.
#[derive(Debug)]
pub struct Drive {
    path: Loop,
    driving: Driving,
    t_min: f64,
    /// Arc length at `t_min + k·DT`.
    s: Vec<f64>,
}

impl Drive {
    /// The motion from `t_min` to `t_max` (seconds; the car is at `driving.start_m` at t = 0).
    pub fn new(path: Loop, driving: Driving, t_min: f64, t_max: f64) -> Drive {
        let speed = |s: f64| driving_speed(&path, &driving, s);
        let n = ((t_max - t_min) / DT).ceil() as usize + 2;
        // Before t = 0 the car approaches at its starting speed; from 0 on the speed follows the
        // path (midpoint rule).
        let mut s = Vec::with_capacity(n);
        let k0 = (-t_min / DT).round() as usize;
        let s0 = driving.start_m;
        let mut cur = s0 - (k0 as f64) * DT * speed(s0);
        for k in 0..n {
            s.push(cur);
            if k >= k0 {
                let mid = cur + 0.5 * DT * speed(cur);
                cur += DT * speed(mid);
            } else {
                cur += DT * speed(s0);
            }
        }
        Drive {
            path,
            driving,
            t_min,
            s,
        }
    }

    /// Arc length at time `t`.
    pub fn arc_length(&self, t: f64) -> f64 {
        let x = ((t - self.t_min) / DT).clamp(0.0, (self.s.len() - 2) as f64);
        let k = x.floor() as usize;
        let f = x - k as f64;
        self.s[k] + f * (self.s[k + 1] - self.s[k])
    }

    /// Speed at time `t`, m/s.
    pub fn speed(&self, t: f64) -> f64 {
        driving_speed(&self.path, &self.driving, self.arc_length(t))
    }

    /// Camera position (z-up world) at arc length `s`: the lane point moved sideways by the weave.
    fn position(&self, s: f64) -> Vec3 {
        let (p, d, _) = self.path.at(s);
        let w = &self.driving;
        let lateral = w.weave_m * (std::f64::consts::TAU * s / w.weave_wavelength_m + w.weave_phase).sin();
        [p[0] - d[1] * lateral, p[1] + d[0] * lateral, CAMERA_HEIGHT_M]
    }

    /// The forward-looking camera's pose (z-up world, vidloc camera axes) at time `t`.
    pub fn camera(&self, t: f64) -> CamToWorld {
        let s = self.arc_length(t);
        let p = self.position(s);
        let (a, b) = (self.position(s - 0.05), self.position(s + 0.05));
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        // Curvature averaged over ±4 m: the body's roll follows the turn smoothly, without a
        // step where an arc meets a straight.
        let curvature = (-4..=4).map(|k| self.path.at(s + k as f64).2).sum::<f64>() / 9.0;
        let v = driving_speed(&self.path, &self.driving, s);
        // The body leans out of the turn (a few tenths of a degree) and pitches over the road's
        // undulation.
        let roll = -0.004 * v * v * curvature;
        let pitch = self.driving.pitch_rad * (std::f64::consts::TAU * s / 37.0).sin();
        camera_pose(p, yaw, pitch, roll)
    }
}

fn driving_speed(path: &Loop, d: &Driving, s: f64) -> f64 {
    let x = (path.distance_to_corner(s) / BRAKING_M).min(1.0);
    let smooth = x * x * (3.0 - 2.0 * x);
    (d.corner_mps + (d.cruise_mps - d.corner_mps) * smooth).clamp(5.0, 15.0)
}
