//! Linear RGB colours and the tone curve that turns radiance into 8-bit sRGB-like values.
//!
//! Shading happens in linear light (so lights add and albedos multiply); only the final pixel goes
//! through the gamma curve, via a lookup table so that no `powf` runs per pixel.

use serde::{Deserialize, Serialize};

/// A linear-light RGB triple, nominally in `[0, 1]` for albedos.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Rgb(pub [f32; 3]);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb([0.0; 3]);
    /// White.
    pub const WHITE: Rgb = Rgb([1.0; 3]);

    /// From 8-bit sRGB-ish components (decoded with gamma 2.2 to linear light).
    pub fn from_srgb8(r: u8, g: u8, b: u8) -> Rgb {
        let f = |c: u8| (c as f32 / 255.0).powf(2.2);
        Rgb([f(r), f(g), f(b)])
    }

    /// Linear interpolation `self + s·(other − self)`.
    #[inline]
    pub fn lerp(self, other: Rgb, s: f32) -> Rgb {
        Rgb(std::array::from_fn(|i| self.0[i] + s * (other.0[i] - self.0[i])))
    }

    /// Scaled by a scalar.
    #[inline]
    pub fn scale(self, s: f32) -> Rgb {
        Rgb(self.0.map(|c| c * s))
    }
}

/// Component-wise product (filtering light by an albedo or a tint).
impl std::ops::Mul for Rgb {
    type Output = Rgb;
    #[inline]
    fn mul(self, other: Rgb) -> Rgb {
        Rgb(std::array::from_fn(|i| self.0[i] * other.0[i]))
    }
}

/// Component-wise sum (adding light).
impl std::ops::Add for Rgb {
    type Output = Rgb;
    #[inline]
    fn add(self, other: Rgb) -> Rgb {
        Rgb(std::array::from_fn(|i| self.0[i] + other.0[i]))
    }
}

/// Number of entries in the tone-curve table; linear values are quantised to this many steps.
const TONE_STEPS: usize = 4096;

/// Linear light in `[0, 1]` → display value in `[0, 255]` (gamma 1/2.2), as a table.
pub struct ToneCurve {
    table: Vec<f32>,
}

impl ToneCurve {
    /// The gamma-2.2 display curve.
    pub fn new() -> ToneCurve {
        let table = (0..TONE_STEPS)
            .map(|i| 255.0 * (i as f32 / (TONE_STEPS - 1) as f32).powf(1.0 / 2.2))
            .collect();
        ToneCurve { table }
    }

    /// Display value in `[0, 255]` (not yet rounded) for linear light `x` (clamped to `[0, 1]`).
    #[inline]
    pub fn apply(&self, x: f32) -> f32 {
        let i = (x.clamp(0.0, 1.0) * (TONE_STEPS - 1) as f32 + 0.5) as usize;
        self.table[i.min(TONE_STEPS - 1)]
    }
}

impl Default for ToneCurve {
    fn default() -> Self {
        ToneCurve::new()
    }
}
