//! A toy RGB-D scene rendered analytically: the camera inside a box room whose walls carry a
//! blocky random colour texture. Depth and scene coordinates are exact, so what a test measures is
//! the forest and RANSAC, not the renderer.

#![allow(dead_code)]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_forest::{DepthCamera, RgbdImage, TrainingFrame};
use vidloc_geometry::{CamToWorld, Pose, Quat, Vec3};

/// Half extents of the room, metres.
pub const ROOM: Vec3 = [2.0, 1.2, 2.5];
/// Side of one texture block, metres.
const BLOCK_M: f64 = 0.3;

pub const WIDTH: usize = 80;
pub const HEIGHT: usize = 60;

pub fn camera() -> DepthCamera {
    DepthCamera {
        fx: 70.0,
        fy: 70.0,
        cx: 40.0,
        cy: 30.0,
    }
}

/// Colour of wall point `p` on the wall perpendicular to `axis` (`side`: the positive one): the
/// wall's own hue, mixed half and half with a random colour per `BLOCK_M` square of the wall.
fn texture(axis: usize, side: bool, p: Vec3) -> [u8; 3] {
    const WALL_HUES: [[f64; 3]; 6] = [
        [230., 40., 40.],
        [40., 200., 60.],
        [40., 60., 230.],
        [220., 210., 40.],
        [200., 50., 210.],
        [40., 210., 210.],
    ];
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    let ia = (p[a] / BLOCK_M).floor() as i64;
    let ib = (p[b] / BLOCK_M).floor() as i64;
    let wall = 2 * axis + side as usize;
    let mut h =
        (ia.wrapping_mul(73_856_093) ^ ib.wrapping_mul(19_349_663) ^ ((wall as i64) * 83_492_791)) as u64;
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^= h >> 33;
    std::array::from_fn(|c| (0.5 * WALL_HUES[wall][c] + 0.5 * ((h >> (8 * c)) & 0xff) as f64) as u8)
}

/// Render the room from `pose`: depth (z in camera, metres), colour, and each pixel's world point.
pub fn render(pose: &CamToWorld) -> (RgbdImage, Vec<Vec3>) {
    let cam = camera();
    let o = pose.position();
    let mut depth = vec![0f32; WIDTH * HEIGHT];
    let mut rgb = vec![0u8; 3 * WIDTH * HEIGHT];
    let mut world = vec![[0.0; 3]; WIDTH * HEIGHT];
    for v in 0..HEIGHT {
        for u in 0..WIDTH {
            let dc = [(u as f64 - cam.cx) / cam.fx, (v as f64 - cam.cy) / cam.fy, 1.0];
            let d = pose.orientation().rotate(dc);
            // Exit distance along the ray (in units of dc, so t is the camera-space depth).
            let (mut t, mut axis, mut side) = (f64::INFINITY, 0, false);
            for k in 0..3 {
                if d[k].abs() > 1e-12 {
                    let bound = if d[k] > 0.0 { ROOM[k] } else { -ROOM[k] };
                    let tk = (bound - o[k]) / d[k];
                    if tk < t {
                        (t, axis, side) = (tk, k, d[k] > 0.0);
                    }
                }
            }
            let p = [o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]];
            let i = v * WIDTH + u;
            depth[i] = t as f32;
            rgb[3 * i..3 * i + 3].copy_from_slice(&texture(axis, side, p));
            world[i] = p;
        }
    }
    (RgbdImage::new(WIDTH, HEIGHT, depth, rgb).unwrap(), world)
}

/// A random camera near the room centre, looking roughly horizontally in any direction.
pub fn random_pose(rng: &mut ChaCha8Rng) -> CamToWorld {
    let yaw = Quat::from_axis_angle(
        [0.0, 1.0, 0.0],
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
    )
    .unwrap();
    let tilt = Quat::from_axis_angle([1.0, 0.0, 0.0], rng.random_range(-0.25..0.25)).unwrap();
    let t = [
        rng.random_range(-0.6..0.6),
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.6..0.6),
    ];
    CamToWorld(Pose::new(yaw * tilt, t))
}

/// `n` training frames from random poses.
pub fn training_frames(n: usize, seed: u64) -> Vec<TrainingFrame> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let pose = random_pose(&mut rng);
            TrainingFrame {
                image: render(&pose).0,
                pose,
            }
        })
        .collect()
}

/// `pose` moved by up to `shift_m` along each axis and turned by up to `turn_rad` about a random
/// axis: a nearby, unseen view.
pub fn perturbed(pose: &CamToWorld, shift_m: f64, turn_rad: f64, rng: &mut ChaCha8Rng) -> CamToWorld {
    let axis = [
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    ];
    let turn = Quat::from_axis_angle(axis, rng.random_range(-turn_rad..turn_rad)).unwrap();
    let p = pose.position();
    let t = std::array::from_fn(|k| p[k] + rng.random_range(-shift_m..shift_m));
    CamToWorld(Pose::new(pose.orientation() * turn, t))
}
