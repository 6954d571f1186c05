//! Lights, per-sequence appearance, and Lambertian shading.
//!
//! Shading is ambient plus diffuse (`albedo · Σ max(0, n·l) · I`) with no shadows: cheap, and
//! enough to give each wall orientation its own brightness. A point light may be confined to one
//! room (as if the walls blocked it), so that two identical rooms are lit identically whatever
//! their neighbours hold.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::color::Rgb;

/// A light source.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Light {
    /// Parallel light travelling along the unit vector `toward` (e.g. `[0, 0, −1]` shines down).
    Directional {
        toward: [f32; 3],
        color: Rgb,
        intensity: f32,
    },
    /// A point light; irradiance falls off as `1 / (1 + (d / falloff)²)`. With `room` set it lights
    /// only surfaces of that room.
    Point {
        position: [f32; 3],
        color: Rgb,
        intensity: f32,
        falloff: f32,
        room: Option<u16>,
    },
}

/// How one sequence's recording differs from another's: lamp brightness and colour, camera
/// exposure and sensor noise. Drawn per sequence; constant within a sequence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Appearance {
    /// Multiplies every light's intensity.
    pub light_scale: f32,
    /// Multiplies every light's colour (white balance of the lamps).
    pub light_tint: Rgb,
    /// Multiplies the scene's ambient light.
    pub ambient_scale: f32,
    /// Multiplies the final linear radiance (camera exposure).
    pub exposure: f32,
    /// Standard deviation of the additive sensor noise, in 8-bit grey levels (0 = none).
    pub noise_sigma: f32,
    /// Fog extinction per metre of depth (0 = clear air): a surface at depth `d` keeps
    /// `exp(−fog_density·d)` of its radiance and takes the rest from `fog_color`.
    pub fog_density: f32,
    /// Radiance of the fog (before exposure); also the sky's colour when there is fog.
    pub fog_color: Rgb,
}

impl Appearance {
    /// Nominal lighting and no sensor noise.
    pub const NEUTRAL: Appearance = Appearance {
        light_scale: 1.0,
        light_tint: Rgb::WHITE,
        ambient_scale: 1.0,
        exposure: 1.0,
        noise_sigma: 0.0,
        fog_density: 0.0,
        fog_color: Rgb::WHITE,
    };

    /// A random variation of the nominal appearance: brightness ±25 %, lamp colour within ±10 %
    /// per channel, ambient ±25 %, exposure ±20 %, noise 1–3 grey levels.
    pub fn random(rng: &mut impl Rng) -> Appearance {
        Appearance {
            light_scale: rng.random_range(0.75..1.25),
            light_tint: Rgb([
                rng.random_range(0.9..1.1),
                rng.random_range(0.9..1.1),
                rng.random_range(0.9..1.1),
            ]),
            ambient_scale: rng.random_range(0.75..1.25),
            exposure: rng.random_range(0.8..1.2),
            noise_sigma: rng.random_range(1.0..3.0),
            ..Appearance::NEUTRAL
        }
    }

    /// The same appearance without sensor noise (what tests compare).
    pub fn noiseless(self) -> Appearance {
        Appearance {
            noise_sigma: 0.0,
            ..self
        }
    }
}

/// The lights of a scene with an appearance applied, ready for shading.
pub(crate) struct LightRig {
    ambient: Rgb,
    lights: Vec<Light>,
    exposure: f32,
}

impl LightRig {
    pub(crate) fn new(ambient: Rgb, lights: &[Light], app: &Appearance) -> LightRig {
        let tint = app.light_tint.scale(app.light_scale);
        let lights = lights
            .iter()
            .map(|l| match *l {
                Light::Directional {
                    toward,
                    color,
                    intensity,
                } => Light::Directional {
                    toward,
                    color: color * tint,
                    intensity,
                },
                Light::Point {
                    position,
                    color,
                    intensity,
                    falloff,
                    room,
                } => Light::Point {
                    position,
                    color: color * tint,
                    intensity,
                    falloff,
                    room,
                },
            })
            .collect();
        LightRig {
            ambient: ambient.scale(app.ambient_scale),
            lights,
            exposure: app.exposure,
        }
    }

    /// Exposed linear radiance of a surface with `albedo` at `p` (normal `sign` along `axis`) in
    /// room `room`.
    #[inline]
    pub(crate) fn shade(&self, albedo: Rgb, p: [f32; 3], axis: u8, sign: f32, room: u16) -> Rgb {
        let a = axis as usize;
        let mut irr = self.ambient;
        for light in &self.lights {
            match *light {
                Light::Directional {
                    toward,
                    color,
                    intensity,
                } => {
                    let c = -sign * toward[a];
                    if c > 0.0 {
                        irr = irr + color.scale(intensity * c);
                    }
                }
                Light::Point {
                    position,
                    color,
                    intensity,
                    falloff,
                    room: only,
                } => {
                    if only.is_some_and(|r| r != room) {
                        continue;
                    }
                    let l = [position[0] - p[0], position[1] - p[1], position[2] - p[2]];
                    let c = sign * l[a];
                    if c > 0.0 {
                        let d2 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
                        let cos = c / d2.sqrt();
                        irr = irr + color.scale(intensity * cos / (1.0 + d2 / (falloff * falloff)));
                    }
                }
            }
        }
        (albedo * irr).scale(self.exposure)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambert_follows_the_cosine_and_ignores_back_faces() {
        let sun = Light::Directional {
            toward: [0.0, -0.6, -0.8],
            color: Rgb::WHITE,
            intensity: 1.0,
        };
        let rig = LightRig::new(Rgb::BLACK, &[sun], &Appearance::NEUTRAL);
        // Floor (normal +z) receives cos = 0.8; a wall facing +y receives 0.6; facing −y nothing.
        let floor = rig.shade(Rgb::WHITE, [0.0; 3], 2, 1.0, 0);
        assert!((floor.0[0] - 0.8).abs() < 1e-6);
        let wall = rig.shade(Rgb::WHITE, [0.0; 3], 1, 1.0, 0);
        assert!((wall.0[1] - 0.6).abs() < 1e-6);
        assert_eq!(rig.shade(Rgb::WHITE, [0.0; 3], 1, -1.0, 0), Rgb::BLACK);
    }

    #[test]
    fn room_confined_point_light() {
        let lamp = Light::Point {
            position: [0.0, 0.0, 2.0],
            color: Rgb::WHITE,
            intensity: 1.0,
            falloff: 1.0,
            room: Some(1),
        };
        let rig = LightRig::new(Rgb::BLACK, &[lamp], &Appearance::NEUTRAL);
        // Straight below at distance 2: cos 1, falloff 1 / (1 + 4).
        let lit = rig.shade(Rgb::WHITE, [0.0; 3], 2, 1.0, 1);
        assert!((lit.0[2] - 0.2).abs() < 1e-6);
        assert_eq!(rig.shade(Rgb::WHITE, [0.0; 3], 2, 1.0, 0), Rgb::BLACK);
    }
}
