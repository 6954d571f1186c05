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

impl ColorJitter {
    /// Applies one random draw to interleaved RGB values in `[0, 1]` (`H×W×3`).
    pub fn apply(&self, rgb: &mut [f32], rng: &mut impl Rng) {
        let b = factor(self.brightness, rng);
        let c = factor(self.contrast, rng);
        let s = factor(self.saturation, rng);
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
