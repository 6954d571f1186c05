//! Rendering one frame: a colour image and a depth map from a camera pose.
//!
//! One ray per pixel through the pixel's integer coordinate (see [`crate::camera`]). The ray
//! direction is `R·(x, y, 1)` without normalisation, so the hit parameter *is* the depth along
//! the optical axis, which is what Kinect-style depth maps (and 7-Scenes) store. Sensor noise is
//! drawn from a generator seeded by the caller (per frame), never from shared state, so frames can
//! be rendered in any order on any thread with identical bytes.

use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vidloc_geometry::CamToWorld;

use crate::camera::Camera;
use crate::color::ToneCurve;
use crate::lighting::{Appearance, LightRig};
use crate::primitive::{Hit, Ray};
use crate::scene::Scene;

/// Mean and standard deviation of the sum of four uniform bytes (Irwin–Hall, n = 4), used to turn
/// one random `u32` into an approximately normal sample.
const BYTE_SUM_MEAN: f32 = 4.0 * 127.5;
const BYTE_SUM_STD: f32 = 147.801_9; // sqrt(4 · (256² − 1) / 12)

/// A renderer for one scene and camera, holding the tables shared by all frames.
pub struct Renderer<'a> {
    scene: &'a Scene,
    camera: Camera,
    tone: ToneCurve,
}

/// Per-pixel ray directions of a posed camera, in world axes (unnormalised, `z_cam = 1`).
struct PosedRays {
    origin: [f32; 3],
    right: [f32; 3],
    down: [f32; 3],
    forward: [f32; 3],
}

impl PosedRays {
    fn new(pose: &CamToWorld) -> PosedRays {
        let m = pose.orientation().to_matrix();
        let col = |j: usize| [m[0][j] as f32, m[1][j] as f32, m[2][j] as f32];
        let p = pose.position();
        PosedRays {
            origin: [p[0] as f32, p[1] as f32, p[2] as f32],
            right: col(0),
            down: col(1),
            forward: col(2),
        }
    }

    #[inline]
    fn ray(&self, x: f32, y: f32) -> Ray {
        let d = std::array::from_fn(|i| x * self.right[i] + y * self.down[i] + self.forward[i]);
        Ray::new(self.origin, d)
    }
}

impl<'a> Renderer<'a> {
    /// A renderer of `scene` through `camera`.
    pub fn new(scene: &'a Scene, camera: Camera) -> Renderer<'a> {
        Renderer {
            scene,
            camera,
            tone: ToneCurve::new(),
        }
    }

    /// The camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The scene.
    pub fn scene(&self) -> &'a Scene {
        self.scene
    }

    /// Renders the view from `pose` into `rgb` (`3·w·h` bytes, row-major `r g b`) and `depth`
    /// (`w·h` metres along the optical axis, 0 where nothing is hit). `noise_seed` seeds the sensor
    /// noise (unused when `appearance.noise_sigma` is 0).
    ///
    /// # Panics
    /// If the buffers do not have the camera's size (a programming error, not bad input).
    pub fn render(
        &self,
        pose: &CamToWorld,
        appearance: &Appearance,
        noise_seed: u64,
        rgb: &mut [u8],
        depth: &mut [f32],
    ) {
        let (w, h) = (self.camera.width as usize, self.camera.height as usize);
        assert_eq!(rgb.len(), 3 * w * h, "colour buffer size");
        assert_eq!(depth.len(), w * h, "depth buffer size");
        let rig = LightRig::new(self.scene.ambient, &self.scene.lights, appearance);
        let sky = self.background(appearance);
        let rays = PosedRays::new(pose);
        let mut noise = (appearance.noise_sigma > 0.0).then(|| ChaCha8Rng::seed_from_u64(noise_seed));
        let sigma = appearance.noise_sigma / BYTE_SUM_STD;
        let (fx, fy, cx, cy) = (
            self.camera.fx as f32,
            self.camera.fy as f32,
            self.camera.cx as f32,
            self.camera.cy as f32,
        );
        for row in 0..h {
            let y = (row as f32 - cy) / fy;
            for col in 0..w {
                let ray = rays.ray((col as f32 - cx) / fx, y);
                let i = row * w + col;
                let (px, d) = match self.scene.cast(&ray) {
                    Some(hit) => (self.shade(&rig, appearance, &ray, &hit), hit.t),
                    None => (sky, 0.0),
                };
                depth[i] = d;
                for (c, &value) in px.iter().enumerate() {
                    let n = match noise.as_mut() {
                        Some(rng) => (byte_sum(rng.next_u32()) - BYTE_SUM_MEAN) * sigma,
                        None => 0.0,
                    };
                    // Round half up (values are non-negative after the clamp) without a libm call.
                    rgb[3 * i + c] = ((value + n).clamp(0.0, 255.0) + 0.5) as u8;
                }
            }
        }
    }

    /// Renders the view from `pose` into new buffers: `(rgb, depth)` as in [`Renderer::render`].
    pub fn render_image(
        &self,
        pose: &CamToWorld,
        appearance: &Appearance,
        noise_seed: u64,
    ) -> (Vec<u8>, Vec<f32>) {
        let mut rgb = vec![0u8; 3 * self.camera.pixels()];
        let mut depth = vec![0f32; self.camera.pixels()];
        self.render(pose, appearance, noise_seed, &mut rgb, &mut depth);
        (rgb, depth)
    }

    /// Display values `[0, 255]` (unrounded) of the surface `hit` seen along `ray`, through the
    /// appearance's fog (by depth along the optical axis).
    #[inline]
    fn shade(&self, rig: &LightRig, app: &Appearance, ray: &Ray, hit: &Hit) -> [f32; 3] {
        let prim = &self.scene.primitives[hit.prim as usize];
        let p = std::array::from_fn(|i| ray.origin[i] + hit.t * ray.dir[i]);
        let (material, u, v) = self.scene.surface(hit, p);
        let albedo = self.scene.materials[material as usize].eval(u, v);
        let mut lin = rig.shade(albedo, p, hit.normal_axis, hit.normal_sign, prim.room());
        if app.fog_density > 0.0 {
            let keep = (-app.fog_density * hit.t).exp();
            lin = lin.scale(keep) + app.fog_color.scale(app.exposure * (1.0 - keep));
        }
        lin.0.map(|c| self.tone.apply(c))
    }

    /// Display values of a ray that hits nothing: the fog where there is fog, else the sky,
    /// tinted and exposed like the lights.
    fn background(&self, app: &Appearance) -> [f32; 3] {
        let lin = if app.fog_density > 0.0 {
            app.fog_color.scale(app.exposure)
        } else {
            (self.scene.sky * app.light_tint).scale(app.exposure)
        };
        lin.0.map(|c| self.tone.apply(c))
    }

    /// Whether every ray of a `cols × rows` grid spread over the image from `pose` hits a surface
    /// of room `room`, i.e. the view shows that room and nothing else.
    pub fn sees_only_room(&self, pose: &CamToWorld, room: usize, cols: u32, rows: u32) -> bool {
        let rays = PosedRays::new(pose);
        let (w, h) = (self.camera.width as f32, self.camera.height as f32);
        (0..rows).all(|r| {
            let v = (r as f32 + 0.5) / rows as f32 * (h - 1.0);
            (0..cols).all(|c| {
                let u = (c as f32 + 0.5) / cols as f32 * (w - 1.0);
                let ray = rays.ray(
                    (u - self.camera.cx as f32) / self.camera.fx as f32,
                    (v - self.camera.cy as f32) / self.camera.fy as f32,
                );
                self.scene
                    .cast(&ray)
                    .is_some_and(|hit| self.scene.primitives[hit.prim as usize].room() as usize == room)
            })
        })
    }
}

/// Sum of the four bytes of `x`.
#[inline]
fn byte_sum(x: u32) -> f32 {
    x.to_le_bytes().iter().map(|&b| b as u32).sum::<u32>() as f32
}
