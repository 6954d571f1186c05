//! Procedural surface textures, evaluated at a point `(u, v)` in metres on a surface.
//!
//! Every texture is a pure function of `(u, v)` and its own parameters (noise is hashed from
//! integer lattice coordinates and a per-texture seed, never drawn from a shared generator), so a
//! surface translated elsewhere in the world looks exactly the same: that is what lets the
//! `aliased` preset build two identical places.

use serde::{Deserialize, Serialize};

use crate::color::Rgb;

/// What a surface looks like.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Texture {
    /// One colour.
    Solid { color: Rgb },
    /// Squares of side `size` metres alternating `a` and `b`.
    Checker { a: Rgb, b: Rgb, size: f32 },
    /// Bands of period `period` metres across `u` (or across `v` when `along_v`); `duty` is the
    /// fraction of each period in colour `b`.
    Stripes {
        a: Rgb,
        b: Rgb,
        period: f32,
        duty: f32,
        along_v: bool,
    },
    /// Fractal value noise blending `a` and `b`; `scale` is the feature size in metres.
    Noise {
        a: Rgb,
        b: Rgb,
        scale: f32,
        octaves: u32,
        seed: u32,
    },
    /// Floor planks: boards `width` wide along `u`, each with its own shade and grain.
    Planks { a: Rgb, b: Rgb, width: f32, seed: u32 },
    /// Square tiles of side `size` separated by grout lines `grout_width` wide.
    Tiles {
        tile: Rgb,
        grout: Rgb,
        size: f32,
        grout_width: f32,
        seed: u32,
    },
    /// A poster `width` × `height` metres: a border around a pattern in `ink` on `paper`.
    Poster {
        width: f32,
        height: f32,
        border: Rgb,
        paper: Rgb,
        ink: Rgb,
        pattern: PosterPattern,
    },
}

/// The motif printed on a poster, in the poster's unit square.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PosterPattern {
    /// A filled disc of the given radius (fraction of the poster's shorter side) at `(cx, cy)`.
    Disc { cx: f32, cy: f32, radius: f32 },
    /// Concentric rings with `count` rings from the centre to the edge.
    Rings { count: f32 },
    /// Diagonal bands: `count` bands across the poster at angle `angle_deg`.
    Diagonal { count: f32, angle_deg: f32 },
    /// A `n × n` checkerboard.
    Checker { n: f32 },
    /// A thick cross (plus sign) of relative arm width `arm`.
    Cross { arm: f32 },
    /// A triangle pointing up, filling the given fraction of the poster.
    Triangle { size: f32 },
    /// Noise blobs thresholded at one half: irregular shapes unique to `seed`.
    Blobs { scale: f32, seed: u32 },
}

impl Texture {
    /// The albedo at surface point `(u, v)` (metres from the surface's texture origin).
    #[inline]
    pub fn eval(&self, u: f32, v: f32) -> Rgb {
        match *self {
            Texture::Solid { color } => color,
            Texture::Checker { a, b, size } => {
                if parity(u / size, v / size) {
                    a
                } else {
                    b
                }
            }
            Texture::Stripes {
                a,
                b,
                period,
                duty,
                along_v,
            } => {
                let x = if along_v { v } else { u } / period;
                if x - ffloor(x) < duty { b } else { a }
            }
            Texture::Noise {
                a,
                b,
                scale,
                octaves,
                seed,
            } => a.lerp(b, fbm(u / scale, v / scale, octaves, seed)),
            Texture::Planks { a, b, width, seed } => {
                let board = ffloor(u / width);
                let shade = hash_unit(board as i32, 7, seed);
                // Grain: stretched noise along the board, plus dark seams between boards.
                let grain = value_noise(u / width * 3.0, v * 0.8 + shade * 31.0, seed ^ 0x9e37);
                let seam = u / width - board;
                let base = a.lerp(b, 0.6 * shade + 0.4 * grain);
                if !(0.03..=0.97).contains(&seam) {
                    base.scale(0.55)
                } else {
                    base
                }
            }
            Texture::Tiles {
                tile,
                grout,
                size,
                grout_width,
                seed,
            } => {
                let fu = u / size - ffloor(u / size);
                let fv = v / size - ffloor(v / size);
                let g = grout_width / size;
                if fu < g || fv < g {
                    grout
                } else {
                    let shade = hash_unit(ffloor(u / size) as i32, ffloor(v / size) as i32, seed);
                    tile.scale(0.85 + 0.3 * shade)
                }
            }
            Texture::Poster {
                width,
                height,
                border,
                paper,
                ink,
                pattern,
            } => {
                let x = u / width;
                let y = v / height;
                let bw = 0.06;
                if !(bw..=1.0 - bw).contains(&x) || !(bw..=1.0 - bw).contains(&y) {
                    return border;
                }
                // Pattern coordinates inside the border, in [0, 1]².
                let px = (x - bw) / (1.0 - 2.0 * bw);
                let py = (y - bw) / (1.0 - 2.0 * bw);
                if pattern.inked(px, py, width / height) {
                    ink
                } else {
                    paper
                }
            }
        }
    }
}

impl PosterPattern {
    /// Whether the pattern puts ink at `(x, y)` in the unit square; `aspect` is width / height.
    #[inline]
    fn inked(&self, x: f32, y: f32, aspect: f32) -> bool {
        match *self {
            PosterPattern::Disc { cx, cy, radius } => {
                let dx = (x - cx) * aspect.max(1.0);
                let dy = (y - cy) / aspect.min(1.0);
                dx * dx + dy * dy < radius * radius
            }
            PosterPattern::Rings { count } => {
                let r = ((x - 0.5).powi(2) + (y - 0.5).powi(2)).sqrt() * 2.0 * count;
                (ffloor(r) as i32) % 2 == 0
            }
            PosterPattern::Diagonal { count, angle_deg } => {
                let (s, c) = angle_deg.to_radians().sin_cos();
                let t = (x * c + y * s) * count;
                t - ffloor(t) < 0.5
            }
            PosterPattern::Checker { n } => parity(x * n, y * n),
            PosterPattern::Cross { arm } => (x - 0.5).abs() < arm / 2.0 || (y - 0.5).abs() < arm / 2.0,
            PosterPattern::Triangle { size } => {
                let m = (1.0 - size) / 2.0;
                let t = (y - m) / size; // 0 at the base, 1 at the apex
                (0.0..=1.0).contains(&t) && (x - 0.5).abs() < (1.0 - t) * size / 2.0
            }
            PosterPattern::Blobs { scale, seed } => fbm(x / scale, y / scale, 2, seed) > 0.5,
        }
    }
}

/// `x.floor()` without a libm call (baseline x86-64 has no `roundss`); valid for |x| < 2³¹.
#[inline]
pub(crate) fn ffloor(x: f32) -> f32 {
    let t = x as i32 as f32;
    if t > x { t - 1.0 } else { t }
}

/// Checkerboard parity of the unit cell containing `(x, y)`.
#[inline]
fn parity(x: f32, y: f32) -> bool {
    ((ffloor(x) as i64 + ffloor(y) as i64) & 1) == 0
}

/// A well-mixed 32-bit hash of a lattice point and a seed (the "lowbias32" finaliser).
#[inline]
fn hash3(x: i32, y: i32, seed: u32) -> u32 {
    let mut h = (x as u32).wrapping_mul(0x8da6_b343)
        ^ (y as u32).wrapping_mul(0xd816_3841)
        ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    h
}

/// Lattice value in `[0, 1)`.
#[inline]
fn hash_unit(x: i32, y: i32, seed: u32) -> f32 {
    (hash3(x, y, seed) >> 8) as f32 / (1u32 << 24) as f32
}

/// Smoothly interpolated value noise in `[0, 1)`, features of unit size.
#[inline]
pub(crate) fn value_noise(x: f32, y: f32, seed: u32) -> f32 {
    let (fx, fy) = (ffloor(x), ffloor(y));
    let (ix, iy) = (fx as i32, fy as i32);
    let (tx, ty) = (x - fx, y - fy);
    let (sx, sy) = (tx * tx * (3.0 - 2.0 * tx), ty * ty * (3.0 - 2.0 * ty));
    let v00 = hash_unit(ix, iy, seed);
    let v10 = hash_unit(ix + 1, iy, seed);
    let v01 = hash_unit(ix, iy + 1, seed);
    let v11 = hash_unit(ix + 1, iy + 1, seed);
    let a = v00 + sx * (v10 - v00);
    let b = v01 + sx * (v11 - v01);
    a + sy * (b - a)
}

/// Fractal sum of `octaves` value-noise layers (lacunarity 2, gain 1/2), normalised to `[0, 1)`.
#[inline]
pub(crate) fn fbm(x: f32, y: f32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut f) = (0.0, 1.0, 0.0, 1.0);
    for o in 0..octaves.max(1) {
        sum += amp * value_noise(x * f, y * f, seed.wrapping_add(o.wrapping_mul(0x68e3_1da4)));
        norm += amp;
        amp *= 0.5;
        f *= 2.0;
    }
    sum / norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_bounded_and_continuous() {
        for i in 0..2000 {
            let x = i as f32 * 0.0137 - 7.0;
            let y = i as f32 * 0.0071 + 3.0;
            let n = fbm(x, y, 3, 5);
            assert!((0.0..1.0).contains(&n), "{n}");
            // A step of 1e-3 feature sizes changes the value only a little (no jumps at cells).
            assert!((fbm(x + 1e-3, y, 3, 5) - n).abs() < 0.02);
        }
    }

    #[test]
    fn seeds_give_different_noise() {
        let diff: f32 = (0..100)
            .map(|i| (value_noise(i as f32 * 0.37, 0.5, 1) - value_noise(i as f32 * 0.37, 0.5, 2)).abs())
            .sum();
        assert!(diff > 10.0, "{diff}");
    }

    #[test]
    fn checker_alternates() {
        let t = Texture::Checker {
            a: Rgb::WHITE,
            b: Rgb::BLACK,
            size: 0.5,
        };
        assert_eq!(t.eval(0.25, 0.25), Rgb::WHITE);
        assert_eq!(t.eval(0.75, 0.25), Rgb::BLACK);
        assert_eq!(t.eval(0.75, 0.75), Rgb::WHITE);
        assert_eq!(t.eval(-0.25, 0.25), Rgb::BLACK);
    }

    #[test]
    fn poster_has_border_and_ink() {
        let t = Texture::Poster {
            width: 1.0,
            height: 1.0,
            border: Rgb::BLACK,
            paper: Rgb::WHITE,
            ink: Rgb([1.0, 0.0, 0.0]),
            pattern: PosterPattern::Disc {
                cx: 0.5,
                cy: 0.5,
                radius: 0.3,
            },
        };
        assert_eq!(t.eval(0.01, 0.5), Rgb::BLACK);
        assert_eq!(t.eval(0.5, 0.5), Rgb([1.0, 0.0, 0.0]));
        assert_eq!(t.eval(0.15, 0.15), Rgb::WHITE);
    }
}
