//! Photometric augmentation for training: random brightness, contrast and saturation.

use rand::Rng;

/// Random colour jitter in the manner of torchvision's `ColorJitter`: each factor is drawn
/// uniformly from `[1 − a, 1 + a]` (`a` the amplitude below) and applied in a fixed order
/// (brightness, contrast, saturation) to colours in `[0, 1]`, clamping after each step.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ColorJitter {
    pub brightness: f32,
    pub contrast: f32,
    pub saturation: f32,
}

impl Default for ColorJitter {
    /// Mild jitter: ±20 % brightness and contrast, ±20 % saturation.
    fn default() -> Self {
        ColorJitter {
            brightness: 0.2,
            contrast: 0.2,
            saturation: 0.2,
        }
    }
}

/// ITU-R BT.601 luma weights, as torchvision's grayscale conversion.
fn luma(p: &[f32]) -> f32 {
    0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2]
}

fn factor(amplitude: f32, rng: &mut impl Rng) -> f32 {
    if amplitude <= 0.0 {
        return 1.0;
    }
    let lo = (1.0 - amplitude).max(0.0);
    rng.random_range(lo..=1.0 + amplitude)
}

/// One drawn set of jitter factors; applying the same draw to every frame of a clip keeps the
/// clip photometrically consistent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JitterDraw {
    pub brightness: f32,
    pub contrast: f32,
    pub saturation: f32,
}

impl ColorJitter {
    /// Draws the three factors.
    pub fn sample(&self, rng: &mut impl Rng) -> JitterDraw {
        let brightness = factor(self.brightness, rng);
        let contrast = factor(self.contrast, rng);
        let saturation = factor(self.saturation, rng);
        JitterDraw {
            brightness,
            contrast,
            saturation,
        }
    }

    /// Applies one random draw to interleaved RGB values in `[0, 1]` (`H×W×3`).
    pub fn apply(&self, rgb: &mut [f32], rng: &mut impl Rng) {
        self.sample(rng).apply(rgb);
    }
}

impl JitterDraw {
    /// Applies the factors to interleaved RGB values in `[0, 1]` (`H×W×3`): brightness scales,
    /// contrast blends with the mean luma of the image, saturation with each pixel's luma.
    pub fn apply(&self, rgb: &mut [f32]) {
        let (b, c, s) = (self.brightness, self.contrast, self.saturation);
        for v in rgb.iter_mut() {
            *v = (*v * b).clamp(0.0, 1.0);
        }
        let pixels = (rgb.len() / 3).max(1) as f32;
        let mean = rgb.chunks_exact(3).map(luma).sum::<f32>() / pixels;
        for v in rgb.iter_mut() {
            *v = ((*v - mean) * c + mean).clamp(0.0, 1.0);
        }
        for p in rgb.chunks_exact_mut(3) {
            let g = luma(p);
            for v in p.iter_mut() {
                *v = ((*v - g) * s + g).clamp(0.0, 1.0);
            }
        }
    }
}
