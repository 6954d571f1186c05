//! From pixels to the float tensor a network reads: `C×H×W`, normalised per channel.

use super::{DepthImage, JitterDraw, RgbImage};

/// Which channels the network input has.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InputMode {
    /// `r g b`.
    Rgb,
    /// `r g b d`.
    Rgbd,
    /// `d`.
    Depth,
}

impl InputMode {
    /// Channels of the tensor.
    pub fn channels(self) -> usize {
        match self {
            InputMode::Rgb => 3,
            InputMode::Rgbd => 4,
            InputMode::Depth => 1,
        }
    }
    /// Whether the colour image is read.
    pub fn uses_color(self) -> bool {
        self != InputMode::Depth
    }
    /// Whether the depth image is read.
    pub fn uses_depth(self) -> bool {
        self != InputMode::Rgb
    }
}

impl std::fmt::Display for InputMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            InputMode::Rgb => "rgb",
            InputMode::Rgbd => "rgbd",
            InputMode::Depth => "depth",
        })
    }
}

impl std::str::FromStr for InputMode {
    type Err = crate::UnknownName;
    fn from_str(s: &str) -> Result<InputMode, crate::UnknownName> {
        match s.to_ascii_lowercase().as_str() {
            "rgb" => Ok(InputMode::Rgb),
            "rgbd" | "rgb-d" => Ok(InputMode::Rgbd),
            "depth" | "d" => Ok(InputMode::Depth),
            other => Err(crate::UnknownName::new("input mode", other, "rgb, rgbd or depth")),
        }
    }
}

/// Per-channel normalisation `(x − mean) / std`, colour in `[0, 1]`, depth in metres
/// (invalid depth stays exactly 0 after normalisation only when `depth_mean` is 0).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Normalization {
    pub mean: [f32; 3],
    pub std: [f32; 3],
    pub depth_mean: f32,
    pub depth_std: f32,
}

impl Normalization {
    /// ImageNet statistics for colour; depth left in metres.
    pub const IMAGENET: Normalization = Normalization {
        mean: [0.485, 0.456, 0.406],
        std: [0.229, 0.224, 0.225],
        depth_mean: 0.0,
        depth_std: 1.0,
    };
}

impl Default for Normalization {
    fn default() -> Self {
        Normalization::IMAGENET
    }
}

/// Builds the `C×H×W` tensor of one frame. `rgb` is needed for colour modes, `depth` for depth
/// modes, both of the same size. Jitter applies to colour only.
///
/// Panics if an image the mode needs is missing or the sizes differ: callers pass what the mode
/// asks for ([`super::Preprocess`] and the frame cache do).
pub fn to_chw(
    rgb: Option<&RgbImage>,
    depth: Option<&DepthImage>,
    mode: InputMode,
    norm: &Normalization,
    jitter: Option<&JitterDraw>,
) -> Vec<f32> {
    let (w, h) = match (rgb, depth) {
        (Some(c), _) => (c.width, c.height),
        (None, Some(d)) => (d.width, d.height),
        (None, None) => panic!("to_chw needs at least one image"),
    };
    let plane = w as usize * h as usize;
    let mut out = Vec::with_capacity(plane * mode.channels());
    if mode.uses_color() {
        let c = rgb.expect("colour image required by the input mode");
        let mut unit: Vec<f32> = c.data.iter().map(|&v| v as f32 / 255.0).collect();
        if let Some(j) = jitter {
            j.apply(&mut unit);
        }
        for ch in 0..3 {
            let (m, s) = (norm.mean[ch], norm.std[ch]);
            out.extend(unit.iter().skip(ch).step_by(3).map(|&v| (v - m) / s));
        }
    }
    if mode.uses_depth() {
        let d = depth.expect("depth image required by the input mode");
        assert_eq!((d.width, d.height), (w, h), "colour and depth sizes differ");
        out.extend(d.data.iter().map(|&v| (v - norm.depth_mean) / norm.depth_std));
    }
    out
}
