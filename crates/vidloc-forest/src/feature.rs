//! Depth-adaptive split features of Shotton et al. (CVPR 2013, §2.1).
//!
//! A feature compares two probes around pixel `p` whose offsets shrink with the depth `D(p)` of
//! `p`, so that the same feature looks at the same patch of the scene whatever the distance:
//!
//! * depth: `D(p + δ1/D(p)) − D(p + δ2/D(p))`
//! * DA-RGB: `I(p + δ1/D(p), c1) − I(p + δ2/D(p), c2)`
//!
//! The offsets `δ` are stored in **metres in the scene** and turned into pixels as
//! `δ · f / D(p)` with the camera's focal length `f`; Shotton's "pixel·metre" offsets are
//! `δ · f`. A model therefore stays valid for images of another resolution of the same scene.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::image::RgbdImage;

/// What a feature compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeatureKind {
    /// Difference of two depth probes (metres).
    Depth,
    /// Difference of colour channel `c1` at the first probe and `c2` at the second (0..255 units).
    Rgb {
        /// Channel of the first probe (0 = R, 1 = G, 2 = B).
        c1: u8,
        /// Channel of the second probe.
        c2: u8,
    },
}

/// Which feature kinds training draws from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FeatureSet {
    /// Depth features only.
    Depth,
    /// DA-RGB features only.
    Rgb,
    /// Both, drawn with equal probability (Shotton's "Depth + DA-RGB", their best).
    DepthAndRgb,
}

/// One split feature: its kind and the two scene-metric offsets `(dx, dy)` of its probes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitFeature {
    /// What is compared.
    pub kind: FeatureKind,
    /// Offset of the first probe, metres in the scene (x right, y down).
    pub offset1: [f32; 2],
    /// Offset of the second probe.
    pub offset2: [f32; 2],
}

impl SplitFeature {
    /// A random feature: kind from `set`, offsets uniform in `±max_offset_m` per axis.
    pub fn random(set: FeatureSet, max_offset_m: f32, rng: &mut ChaCha8Rng) -> SplitFeature {
        let depth = match set {
            FeatureSet::Depth => true,
            FeatureSet::Rgb => false,
            FeatureSet::DepthAndRgb => rng.random::<bool>(),
        };
        let kind = if depth {
            FeatureKind::Depth
        } else {
            FeatureKind::Rgb {
                c1: rng.random_range(0..3),
                c2: rng.random_range(0..3),
            }
        };
        let mut off = || {
            [
                rng.random_range(-max_offset_m..=max_offset_m),
                rng.random_range(-max_offset_m..=max_offset_m),
            ]
        };
        SplitFeature {
            kind,
            offset1: off(),
            offset2: off(),
        }
    }

    /// The response at pixel `(u, v)` of depth `depth` (metres, > 0) in `image`, whose camera
    /// has focal lengths `focal` (pixels).
    #[inline]
    pub fn response(&self, image: &RgbdImage, focal: [f32; 2], u: u16, v: u16, depth: f32) -> f32 {
        let sx = focal[0] / depth;
        let sy = focal[1] / depth;
        let probe = |o: [f32; 2]| {
            (
                round_to_pixel(u as f32 + o[0] * sx),
                round_to_pixel(v as f32 + o[1] * sy),
            )
        };
        let (x1, y1) = probe(self.offset1);
        let (x2, y2) = probe(self.offset2);
        match self.kind {
            FeatureKind::Depth => image.probe_depth(x1, y1) - image.probe_depth(x2, y2),
            FeatureKind::Rgb { c1, c2 } => image.probe_rgb(x1, y1, c1) - image.probe_rgb(x2, y2, c2),
        }
    }
}

/// `x.round() as i32` (halves away from zero) without the libm call that `f32::round` is on
/// x86-64 without SSE4.1 (5 % of training time in `perf`, where a response costs a few ns):
/// truncate, then step by one when the dropped fraction is a half or more. Exact for
/// `|x| < 2²³` (the fraction is then exact); beyond, as `as i32`, it saturates.
#[inline]
fn round_to_pixel(x: f32) -> i32 {
    let t = x as i32;
    let frac = x - t as f32;
    t.saturating_add((frac >= 0.5) as i32)
        .saturating_sub((frac <= -0.5) as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image() -> RgbdImage {
        // 4×3, depth = 1 + column, red = 10·column, green = 10·row, blue = 0.
        let (w, h) = (4, 3);
        let mut depth = vec![0.0; w * h];
        let mut rgb = vec![0u8; 3 * w * h];
        for v in 0..h {
            for u in 0..w {
                depth[v * w + u] = 1.0 + u as f32;
                rgb[3 * (v * w + u)] = 10 * u as u8;
                rgb[3 * (v * w + u) + 1] = 10 * v as u8;
            }
        }
        depth[2 * w + 3] = 0.0; // no reading at (3, 2)
        RgbdImage::new(w, h, depth, rgb).unwrap()
    }

    #[test]
    fn offsets_scale_with_inverse_depth() {
        let img = image();
        // Focal 2 px: at depth 1 an offset of 0.5 m is 1 px.
        let f = SplitFeature {
            kind: FeatureKind::Depth,
            offset1: [0.5, 0.0],
            offset2: [0.0, 0.0],
        };
        assert_eq!(f.response(&img, [2.0, 2.0], 0, 0, 1.0), 2.0 - 1.0);
        // At depth 0.5 the same offset is 2 px.
        assert_eq!(f.response(&img, [2.0, 2.0], 0, 0, 0.5), 3.0 - 1.0);
        // At depth 4 it is 0.25 px: both probes hit the same pixel.
        assert_eq!(f.response(&img, [2.0, 2.0], 1, 0, 4.0), 0.0);
    }

    #[test]
    fn rgb_probe_compares_channels_and_clamps_to_the_border() {
        let img = image();
        let f = SplitFeature {
            kind: FeatureKind::Rgb { c1: 0, c2: 1 },
            offset1: [10.0, 0.0],
            offset2: [0.0, 10.0],
        };
        // First probe clamps to column 3 (red 30), second to row 2 (green 20).
        assert_eq!(f.response(&img, [1.0, 1.0], 0, 0, 1.0), 30.0 - 20.0);
    }

    #[test]
    fn missing_depth_reads_as_far() {
        let img = image();
        let f = SplitFeature {
            kind: FeatureKind::Depth,
            offset1: [1.0, 1.0],
            offset2: [0.0, 0.0],
        };
        assert_eq!(f.response(&img, [1.0, 1.0], 2, 1, 1.0), NO_READING - 3.0);
    }

    const NO_READING: f32 = crate::image::NO_READING_DEPTH_M;

    #[test]
    fn round_to_pixel_is_round() {
        let mut x = -40.0f32;
        while x < 40.0 {
            for y in [x, x.next_up(), x.next_down()] {
                assert_eq!(round_to_pixel(y), y.round() as i32, "{y}");
            }
            x += 0.125;
        }
        for y in [
            0.49999997f32,
            -0.49999997,
            0.5,
            -0.5,
            1.5,
            -1.5,
            8388607.0,
            1e10,
            -1e10,
        ] {
            assert_eq!(round_to_pixel(y), y.round() as i32, "{y}");
        }
    }
}
