//! Hand-held camera trajectories: a person walking from place to place (and room to room) while
//! looking around.
//!
//! The walking path is a centripetal Catmull–Rom spline through random waypoints in the rooms'
//! free space, passing through doorways straight on (three collinear control points per door).
//! The whole spline is checked against the floorplan and re-planned from an earlier waypoint
//! wherever it comes too close, so the camera keeps its clearance from walls and objects. Along the path the walker's speed varies
//! smoothly; the view follows the (low-pass filtered) walking direction plus a slow look-around,
//! a slight downward pitch, a little roll, head bob and hand tremor.

use std::f64::consts::TAU;

use rand::Rng;
use serde::{Deserialize, Serialize};
use vidloc_geometry::CamToWorld;

use crate::SynthError;
use crate::camera::camera_pose;
use crate::floorplan::Floorplan;

/// Everything that shapes a trajectory. Angles in degrees, lengths in metres, times in seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryParams {
    /// Frames per second of the recording.
    pub fps: f64,
    /// Mean walking speed (each sequence scales it by a random factor in 0.8–1.2).
    pub speed_mean: f64,
    /// Walking speed is kept within these bounds.
    pub speed_min: f64,
    pub speed_max: f64,
    /// Minimum distance from the camera to any wall or object.
    pub clearance: f64,
    /// Minimum distance from a waypoint to any wall or object.
    pub waypoint_clearance: f64,
    /// Minimum distance between consecutive waypoints.
    pub waypoint_spacing: f64,
    /// Chance of picking another spot in the same room rather than walking through a door (unless
    /// the room sets its own, see [`crate::floorplan::Zone::stay_probability`]).
    pub stay_probability: f64,
    /// Distance before and after a doorway of the control points that make the path cross it
    /// straight on.
    pub door_approach: f64,
    /// Mean camera height above the floor, and the per-sequence spread around it.
    pub height: f64,
    pub height_spread: f64,
    /// Vertical head bob amplitude and step frequency (Hz).
    pub bob: f64,
    pub step_hz: f64,
    /// Time constant of the low-pass filter on the walking direction.
    pub heading_smoothing_s: f64,
    /// Amplitude of the horizontal look-around and its frequency range (Hz).
    pub look_deg: f64,
    pub look_hz: [f64; 2],
    /// Glances: every `glance_gap_s` (random in the range) the walker turns, over
    /// `glance_turn_s`, to look at a random spot on a wall of the room it is in, holds the gaze for
    /// `glance_hold_s` (tracking the spot while walking) and turns back. Only spots between
    /// `glance_turn_deg` away from the walking direction are chosen: glances look aside (ahead is
    /// where one looks anyway), and nobody looks backwards while walking.
    pub glance_gap_s: [f64; 2],
    pub glance_hold_s: [f64; 2],
    pub glance_turn_s: f64,
    pub glance_turn_deg: [f64; 2],
    /// Fastest the head turns during a glance (degrees per second).
    pub glance_max_rate_deg: f64,
    /// Mean pitch (negative looks down) and its slow variation.
    pub pitch_deg: f64,
    pub pitch_var_deg: f64,
    /// Amplitude of slow roll.
    pub roll_deg: f64,
    /// Hand tremor: rotation amplitude and translation amplitude, at 2–5 Hz.
    pub tremor_deg: f64,
    pub tremor_m: f64,
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        TrajectoryParams {
            fps: 30.0,
            speed_mean: 0.3,
            speed_min: 0.1,
            speed_max: 0.5,
            clearance: 0.3,
            waypoint_clearance: 0.5,
            waypoint_spacing: 1.0,
            stay_probability: 0.35,
            door_approach: 0.6,
            height: 1.45,
            height_spread: 0.1,
            bob: 0.012,
            step_hz: 1.8,
            heading_smoothing_s: 0.6,
            look_deg: 25.0,
            look_hz: [0.05, 0.2],
            glance_gap_s: [1.5, 4.0],
            glance_hold_s: [1.0, 2.5],
            glance_turn_s: 1.5,
            glance_turn_deg: [40.0, 110.0],
            glance_max_rate_deg: 90.0,
            pitch_deg: -5.0,
            pitch_var_deg: 7.0,
            roll_deg: 2.5,
            tremor_deg: 0.3,
            tremor_m: 0.003,
        }
    }
}

/// A sum of sinusoids with random phases: a smooth, bounded, deterministic wiggle.
struct Wiggle {
    terms: Vec<(f64, f64, f64)>, // (amplitude, angular frequency, phase)
}

impl Wiggle {
    /// Terms with the given amplitudes, each at a random frequency in `hz`.
    fn new(rng: &mut impl Rng, amplitudes: &[f64], hz: [f64; 2]) -> Wiggle {
        let terms = amplitudes
            .iter()
            .map(|&a| {
                (
                    a,
                    TAU * rng.random_range(hz[0]..hz[1]),
                    rng.random_range(0.0..TAU),
                )
            })
            .collect();
        Wiggle { terms }
    }

    fn at(&self, t: f64) -> f64 {
        self.terms.iter().map(|&(a, w, p)| a * (w * t + p).sin()).sum()
    }
}

/// A look at a spot: turning towards it over `turn` seconds from `start`, holding until `end`,
/// turning back over `turn` seconds.
struct Glance {
    start: f64,
    end: f64,
    turn: f64,
    target: [f64; 3],
}

impl Glance {
    /// How much the gaze is on the target at time `t`, 0–1 (smoothstep ramps).
    fn weight(&self, t: f64) -> f64 {
        let ramp = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            x * x * (3.0 - 2.0 * x)
        };
        ramp((t - self.start) / self.turn).min(ramp((self.end + self.turn - t) / self.turn))
    }
}

/// The glances of a walk: spots on the walls of the room the walker is in when each starts.
fn plan_glances(
    plan: &Floorplan,
    params: &TrajectoryParams,
    duration: f64,
    position_at: impl Fn(f64) -> ([f64; 2], f64),
    rng: &mut impl Rng,
) -> Vec<Glance> {
    let mut out = Vec::new();
    let mut t = rng.random_range(0.0..params.glance_gap_s[1]);
    while t < duration {
        let hold = rng.random_range(params.glance_hold_s[0]..params.glance_hold_s[1]);
        let (p, heading) = position_at(t);
        let target = plan.zone_at(p).and_then(|room| {
            let z = &plan.zones[room];
            (0..20).find_map(|_| {
                let (u, v) = (rng.random_range(0.1..0.9), rng.random_range(1.0..2.0));
                let spot = match rng.random_range(0..4) {
                    0 => [z.min[0], z.min[1] + u * (z.max[1] - z.min[1]), v],
                    1 => [z.max[0], z.min[1] + u * (z.max[1] - z.min[1]), v],
                    2 => [z.min[0] + u * (z.max[0] - z.min[0]), z.min[1], v],
                    _ => [z.min[0] + u * (z.max[0] - z.min[0]), z.max[1], v],
                };
                let turn = wrap_angle((spot[1] - p[1]).atan2(spot[0] - p[0]) - heading)
                    .abs()
                    .to_degrees();
                (params.glance_turn_deg[0]..=params.glance_turn_deg[1])
                    .contains(&turn)
                    .then_some(spot)
            })
        });
        if let Some(target) = target {
            out.push(Glance {
                start: t,
                end: t + params.glance_turn_s + hold,
                turn: params.glance_turn_s,
                target,
            });
        }
        t += 2.0 * params.glance_turn_s
            + hold
            + rng.random_range(params.glance_gap_s[0]..params.glance_gap_s[1]);
    }
    out
}

/// `a` wrapped to `(−π, π]`.
fn wrap_angle(a: f64) -> f64 {
    a - TAU * ((a + std::f64::consts::PI) / TAU).ceil() + TAU
}

/// A polyline densely sampling the accepted spline, with cumulative arc length.
struct Path {
    points: Vec<[f64; 2]>,
    arc: Vec<f64>,
}

impl Path {
    fn length(&self) -> f64 {
        *self.arc.last().unwrap_or(&0.0)
    }

    fn push(&mut self, p: [f64; 2]) {
        let s = match self.points.last() {
            Some(q) => self.length() + (p[0] - q[0]).hypot(p[1] - q[1]),
            None => 0.0,
        };
        self.points.push(p);
        self.arc.push(s);
    }

    /// Position at arc length `s` (clamped to the path).
    fn at(&self, s: f64) -> [f64; 2] {
        let s = s.clamp(0.0, self.length());
        let i = self
            .arc
            .partition_point(|&a| a < s)
            .clamp(1, self.points.len() - 1);
        let (s0, s1) = (self.arc[i - 1], self.arc[i]);
        let f = if s1 > s0 { (s - s0) / (s1 - s0) } else { 0.0 };
        let (a, b) = (self.points[i - 1], self.points[i]);
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }
}

/// Sample spacing along the spline when checking clearance and building the path.
const SAMPLE_STEP_M: f64 = 0.01;

/// Centripetal Catmull–Rom point between `p1` (s = 0) and `p2` (s = 1) with neighbours `p0`, `p3`.
fn catmull_rom(p0: [f64; 2], p1: [f64; 2], p2: [f64; 2], p3: [f64; 2], s: f64) -> [f64; 2] {
    let knot = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).hypot(a[1] - b[1])).sqrt().max(1e-9);
    let t0 = 0.0;
    let t1 = t0 + knot(p0, p1);
    let t2 = t1 + knot(p1, p2);
    let t3 = t2 + knot(p2, p3);
    let t = t1 + s * (t2 - t1);
    let lerp = |a: [f64; 2], b: [f64; 2], ta: f64, tb: f64| {
        let w = (t - ta) / (tb - ta);
        [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])]
    };
    let a1 = lerp(p0, p1, t0, t1);
    let a2 = lerp(p1, p2, t1, t2);
    let a3 = lerp(p2, p3, t2, t3);
    let b1 = lerp(a1, a2, t0, t2);
    let b2 = lerp(a2, a3, t1, t3);
    lerp(b1, b2, t1, t2)
}

/// A control point of the walking spline.
#[derive(Debug, Clone, Copy)]
struct Control {
    p: [f64; 2],
    /// Room the walker is in at this point.
    room: usize,
    /// A free-standing spot (as opposed to a doorway approach point): the path may be cut back to
    /// it and re-planned from there.
    spot: bool,
}

/// Plans the walking path: random moves extend the control points until the path is long enough,
/// then the whole spline is checked against the floorplan and, where it comes too close to a wall
/// or object, cut back to a spot before the offending stretch and re-planned from there.
struct Planner<'a> {
    plan: &'a Floorplan,
    params: &'a TrajectoryParams,
    controls: Vec<Control>,
}

/// Re-planning rounds before giving up.
const MAX_REPLANS: usize = 2000;

impl<'a> Planner<'a> {
    /// The spline samples of segment `i` (from control `i` to `i + 1`), excluding its start;
    /// the ends use reflected phantom neighbours.
    fn segment(controls: &[Control], i: usize) -> Vec<[f64; 2]> {
        let p1 = controls[i].p;
        let p2 = controls[i + 1].p;
        let reflect = |a: [f64; 2], b: [f64; 2]| [2.0 * a[0] - b[0], 2.0 * a[1] - b[1]];
        let p0 = if i == 0 {
            reflect(p1, p2)
        } else {
            controls[i - 1].p
        };
        let p3 = controls.get(i + 2).map_or_else(|| reflect(p2, p1), |c| c.p);
        let n = ((p1[0] - p2[0]).hypot(p1[1] - p2[1]) / SAMPLE_STEP_M)
            .ceil()
            .max(2.0) as usize;
        (1..=n)
            .map(|k| catmull_rom(p0, p1, p2, p3, k as f64 / n as f64))
            .collect()
    }

    /// Index of the first spline segment that comes closer than the clearance to a wall or object.
    fn first_bad_segment(&self) -> Option<usize> {
        (0..self.controls.len().saturating_sub(1)).find(|&i| {
            Planner::segment(&self.controls, i)
                .iter()
                .any(|&p| self.plan.clearance(p) < self.params.clearance)
        })
    }

    /// Length of the control polygon (close to the spline's; the sampled path is measured again).
    fn polygon_length(&self) -> f64 {
        self.controls
            .windows(2)
            .map(|w| (w[0].p[0] - w[1].p[0]).hypot(w[0].p[1] - w[1].p[1]))
            .sum()
    }

    /// A random spot in `room` with the waypoint clearance, far enough from the last control point.
    fn random_spot(&self, rng: &mut impl Rng, room: usize) -> Option<Control> {
        let z = &self.plan.zones[room];
        let m = self.params.waypoint_clearance;
        if z.max[0] - z.min[0] <= 2.0 * m || z.max[1] - z.min[1] <= 2.0 * m {
            return None;
        }
        (0..200).find_map(|_| {
            let p = [
                rng.random_range(z.min[0] + m..z.max[0] - m),
                rng.random_range(z.min[1] + m..z.max[1] - m),
            ];
            let far = self
                .controls
                .last()
                .is_none_or(|q| (p[0] - q.p[0]).hypot(p[1] - q.p[1]) >= self.params.waypoint_spacing);
            (far && self.plan.clearance(p) >= m).then_some(Control { p, room, spot: true })
        })
    }

    /// Walks to another spot in the current room.
    fn stay(&mut self, rng: &mut impl Rng) -> bool {
        let room = self.controls.last().expect("a start").room;
        self.random_spot(rng, room)
            .map(|c| self.controls.push(c))
            .is_some()
    }

    /// Walks through a random door of the current room to a spot in the next room.
    fn move_through_door(&mut self, rng: &mut impl Rng) -> bool {
        let room = self.controls.last().expect("a start").room;
        let doors: Vec<_> = self.plan.doors_of(room).copied().collect();
        if doors.is_empty() {
            return false;
        }
        let door = doors[rng.random_range(0..doors.len())];
        let next = if door.rooms[0] == room {
            door.rooms[1]
        } else {
            door.rooms[0]
        };
        let (a, c) = (door.axis, door.center);
        let here = &self.plan.zones[room];
        let sign = if (here.min[a] + here.max[a]) / 2.0 < c[a] {
            1.0
        } else {
            -1.0
        };
        let mut before = c;
        before[a] -= sign * self.params.door_approach;
        let mut after = c;
        after[a] += sign * self.params.door_approach;
        self.controls.push(Control {
            p: before,
            room,
            spot: false,
        });
        self.controls.push(Control {
            p: c,
            room: next,
            spot: false,
        });
        self.controls.push(Control {
            p: after,
            room: next,
            spot: false,
        });
        match self.random_spot(rng, next) {
            Some(spot) => {
                self.controls.push(spot);
                true
            }
            None => {
                self.controls.truncate(self.controls.len() - 3);
                false
            }
        }
    }

    /// Extends the control points by random moves until their polygon is `length` long.
    fn extend_to(&mut self, rng: &mut impl Rng, length: f64) -> Result<(), SynthError> {
        while self.polygon_length() < length {
            // Preferred move first, the other as a fallback (e.g. a room without doors).
            let room = self.controls.last().expect("a start").room;
            let stay_probability = self.plan.zones[room]
                .stay_probability
                .unwrap_or(self.params.stay_probability);
            let stay_first = rng.random::<f64>() < stay_probability;
            let moved = [stay_first, !stay_first].into_iter().any(|stay| {
                if stay {
                    self.stay(rng)
                } else {
                    self.move_through_door(rng)
                }
            });
            if !moved {
                let room = self.controls.last().map_or(0, |c| c.room);
                return Err(SynthError::Trajectory(format!(
                    "no free spot to walk to in room {room}"
                )));
            }
        }
        Ok(())
    }

    /// Plans control points whose spline keeps the clearance and is at least `length` long.
    fn plan(&mut self, rng: &mut impl Rng, length: f64) -> Result<Path, SynthError> {
        let mut setbacks = 0;
        for _ in 0..MAX_REPLANS {
            self.extend_to(rng, length + 1.0)?;
            match self.first_bad_segment() {
                None => {
                    let mut path = Path {
                        points: Vec::new(),
                        arc: Vec::new(),
                    };
                    path.push(self.controls[0].p);
                    for i in 0..self.controls.len() - 1 {
                        for p in Planner::segment(&self.controls, i) {
                            path.push(p);
                        }
                    }
                    if path.length() >= length {
                        return Ok(path);
                    }
                    // Rare: the spline is shorter than its margin; walk on.
                    let target = self.polygon_length() + 1.0;
                    self.extend_to(rng, target)?;
                }
                Some(i) => {
                    // Cut back to a spot before the bad stretch, further back after repeated
                    // failures (the cause may be an earlier control point bending the curve).
                    setbacks += 1;
                    let back = setbacks / 10;
                    let limit = (i + 1).saturating_sub(back);
                    let keep = (0..limit).rev().find(|&k| self.controls[k].spot).unwrap_or(0);
                    self.controls.truncate(keep + 1);
                }
            }
        }
        Err(SynthError::Trajectory(format!(
            "no path keeping {:.2} m from walls found in {MAX_REPLANS} attempts",
            self.params.clearance
        )))
    }
}

/// A camera trajectory of `frames` frames through `plan`, starting in room `start_room`.
pub fn generate(
    plan: &Floorplan,
    params: &TrajectoryParams,
    frames: usize,
    start_room: usize,
    rng: &mut impl Rng,
) -> Result<Vec<CamToWorld>, SynthError> {
    let dt = 1.0 / params.fps;
    // Speed profile first: it fixes how much path is needed.
    let speed_mean = params.speed_mean * rng.random_range(0.8..1.2);
    let speed = Wiggle::new(rng, &[0.35, 0.15], [0.03, 0.3]);
    let speeds: Vec<f64> = (0..frames)
        .map(|k| (speed_mean * (1.0 + speed.at(k as f64 * dt))).clamp(params.speed_min, params.speed_max))
        .collect();
    let mut arc = Vec::with_capacity(frames);
    let mut s = 0.0;
    for v in &speeds {
        arc.push(s);
        s += v * dt;
    }

    let mut planner = Planner {
        plan,
        params,
        controls: Vec::new(),
    };
    let start = planner
        .random_spot(rng, start_room)
        .ok_or_else(|| SynthError::Trajectory(format!("no free spot in room {start_room}")))?;
    planner.controls.push(start);
    let path = planner.plan(rng, s + 0.2)?;

    // Walking direction, unwrapped and low-pass filtered forwards and backwards (no lag).
    let mut heading: Vec<f64> = arc
        .iter()
        .map(|&s| {
            let (a, b) = (path.at(s - 0.05), path.at(s + 0.05));
            (b[1] - a[1]).atan2(b[0] - a[0])
        })
        .collect();
    for k in 1..heading.len() {
        let d = heading[k] - heading[k - 1];
        heading[k] -= TAU * (d / TAU).round();
    }
    let alpha = 1.0 - (-dt / params.heading_smoothing_s).exp();
    for k in 1..heading.len() {
        heading[k] = heading[k - 1] + alpha * (heading[k] - heading[k - 1]);
    }
    for k in (0..heading.len().saturating_sub(1)).rev() {
        heading[k] = heading[k + 1] + alpha * (heading[k] - heading[k + 1]);
    }

    let look_main = params.look_deg * rng.random_range(0.6..1.0);
    let look = Wiggle::new(rng, &[look_main, params.look_deg * 0.35], params.look_hz);
    let pitch = Wiggle::new(
        rng,
        &[params.pitch_var_deg, params.pitch_var_deg * 0.4],
        [0.03, 0.15],
    );
    let roll = Wiggle::new(rng, &[params.roll_deg], [0.05, 0.2]);
    let tremor: [Wiggle; 3] =
        std::array::from_fn(|_| Wiggle::new(rng, &[params.tremor_deg, params.tremor_deg * 0.5], [2.0, 5.0]));
    let shake: [Wiggle; 3] = std::array::from_fn(|_| Wiggle::new(rng, &[params.tremor_m], [2.0, 5.0]));
    let sway = Wiggle::new(rng, &[0.03], [0.02, 0.08]);
    let height = params.height + rng.random_range(-params.height_spread..=params.height_spread);
    let step_phase = rng.random_range(0.0..TAU);
    let frame_at = |t: f64| ((t / dt).round() as usize).min(frames.saturating_sub(1));
    let glances = plan_glances(
        plan,
        params,
        frames as f64 * dt,
        |t| (path.at(arc[frame_at(t)]), heading[frame_at(t)]),
        rng,
    );

    let positions: Vec<[f64; 3]> = (0..frames)
        .map(|k| {
            let t = k as f64 * dt;
            let xy = path.at(arc[k]);
            let bob = params.bob
                * (speeds[k] / speed_mean).min(1.5)
                * (TAU * params.step_hz * t + step_phase).sin();
            [
                xy[0] + shake[0].at(t),
                xy[1] + shake[1].at(t),
                height + bob + sway.at(t) + shake[2].at(t),
            ]
        })
        .collect();
    let base_yaw: Vec<f64> = (0..frames)
        .map(|k| heading[k] + look.at(k as f64 * dt).to_radians())
        .collect();
    let base_pitch: Vec<f64> = (0..frames)
        .map(|k| (params.pitch_deg + pitch.at(k as f64 * dt)).to_radians())
        .collect();
    let (glance_yaw, glance_pitch) = glance_offsets(&glances, &positions, &base_yaw, &base_pitch, params);

    Ok((0..frames)
        .map(|k| {
            let t = k as f64 * dt;
            let yaw = base_yaw[k] + glance_yaw[k] + tremor[0].at(t).to_radians();
            let pitch = base_pitch[k] + glance_pitch[k] + tremor[1].at(t).to_radians();
            let roll = (roll.at(t) + tremor[2].at(t)).to_radians();
            camera_pose(positions[k], yaw, pitch, roll)
        })
        .collect())
}

/// Largest turn (either way) a glance makes away from the walking direction, radians.
const GLANCE_MAX_OFFSET: f64 = 2.1; // 120°
/// Largest elevation of a glance, radians.
const GLANCE_MAX_PITCH: f64 = 0.4;

/// Per-frame yaw and pitch added by the glances: the direction to the glance's target relative to
/// the walker's own view, unwrapped over time (so a target passing behind does not flip the head
/// round), capped at ±120°, weighted by the glance's ramps, and rate-limited to
/// `glance_max_rate_deg` so that walking past a close target never whips the camera round.
fn glance_offsets(
    glances: &[Glance],
    positions: &[[f64; 3]],
    base_yaw: &[f64],
    base_pitch: &[f64],
    params: &TrajectoryParams,
) -> (Vec<f64>, Vec<f64>) {
    let dt = 1.0 / params.fps;
    let n = positions.len();
    let (mut yaw, mut pitch) = (vec![0.0; n], vec![0.0; n]);
    for g in glances {
        let first = (g.start / dt).ceil() as usize;
        let last = (((g.end + g.turn) / dt).floor() as usize).min(n.saturating_sub(1));
        let mut prev: Option<f64> = None;
        for k in first..=last.min(n.saturating_sub(1)) {
            let p = positions[k];
            let (dx, dy, dz) = (g.target[0] - p[0], g.target[1] - p[1], g.target[2] - p[2]);
            let mut d = wrap_angle(dy.atan2(dx) - base_yaw[k]);
            if let Some(q) = prev {
                d = q + wrap_angle(d - q);
            }
            prev = Some(d);
            let w = g.weight(k as f64 * dt);
            yaw[k] = w * d.clamp(-GLANCE_MAX_OFFSET, GLANCE_MAX_OFFSET);
            let elevation = dz.atan2(dx.hypot(dy)).clamp(-GLANCE_MAX_PITCH, GLANCE_MAX_PITCH);
            pitch[k] = w * (elevation - base_pitch[k]);
        }
    }
    let step = params.glance_max_rate_deg.to_radians() * dt;
    for v in [&mut yaw, &mut pitch] {
        for k in 1..n {
            v[k] = v[k - 1] + (v[k] - v[k - 1]).clamp(-step, step);
        }
    }
    (yaw, pitch)
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    #[test]
    fn catmull_rom_interpolates_its_control_points() {
        let (p0, p1, p2, p3) = ([0.0, 0.0], [1.0, 0.5], [2.0, 0.0], [3.0, 1.0]);
        let a = catmull_rom(p0, p1, p2, p3, 0.0);
        let b = catmull_rom(p0, p1, p2, p3, 1.0);
        assert!((a[0] - 1.0).abs() < 1e-12 && (a[1] - 0.5).abs() < 1e-12);
        assert!((b[0] - 2.0).abs() < 1e-12 && b[1].abs() < 1e-12);
    }

    #[test]
    fn angles_wrap_into_a_half_open_turn() {
        for (a, w) in [
            (0.0, 0.0),
            (3.0 * PI, PI),
            (-PI, PI),
            (PI, PI),
            (-0.5, -0.5),
            (7.0, 7.0 - TAU),
        ] {
            assert!((wrap_angle(a) - w).abs() < 1e-12, "{a} -> {}", wrap_angle(a));
        }
    }

    #[test]
    fn glance_weight_ramps_up_holds_and_ramps_down() {
        let g = Glance {
            start: 1.0,
            end: 3.0,
            turn: 1.0,
            target: [0.0; 3],
        };
        assert_eq!(g.weight(0.5), 0.0);
        assert_eq!(g.weight(1.5), 0.5);
        assert_eq!(g.weight(2.5), 1.0);
        assert_eq!(g.weight(3.5), 0.5);
        assert_eq!(g.weight(4.5), 0.0);
    }

    #[test]
    fn path_lookup_interpolates_by_arc_length() {
        let mut p = Path {
            points: vec![],
            arc: vec![],
        };
        p.push([0.0, 0.0]);
        p.push([1.0, 0.0]);
        p.push([1.0, 2.0]);
        assert_eq!(p.length(), 3.0);
        assert_eq!(p.at(0.5), [0.5, 0.0]);
        assert_eq!(p.at(2.0), [1.0, 1.0]);
        assert_eq!(p.at(9.0), [1.0, 2.0]);
    }
}
