//! The decoded RGB-D frame the forest reads, and the depth camera that backprojects it.
//!
//! The forest only needs pixel lookups, so it keeps its own flat view of a frame (depth in metres,
//! colour HWC) instead of depending on how the data crate stores images.

use vidloc_geometry::Vec3;

use crate::ForestError;

/// Depth value used for pixels without a reading (0) when a feature probes them: a large constant,
/// as in Shotton et al., so that "no reading" behaves like "very far away".
pub const NO_READING_DEPTH_M: f32 = 100.0;

/// A depth map (metres, 0 = no reading) and a colour image of the same size (RGB, HWC, u8).
#[derive(Debug, Clone, PartialEq)]
pub struct RgbdImage {
    width: usize,
    height: usize,
    depth: Vec<f32>,
    rgb: Vec<u8>,
}

impl RgbdImage {
    /// From a `width × height` depth map in metres and a colour image of the same size.
    pub fn new(width: usize, height: usize, depth: Vec<f32>, rgb: Vec<u8>) -> Result<RgbdImage, ForestError> {
        if width == 0 || height == 0 || width > u16::MAX as usize || height > u16::MAX as usize {
            return Err(ForestError::ImageSize { width, height });
        }
        if depth.len() != width * height || rgb.len() != 3 * width * height {
            return Err(ForestError::ImageBuffers {
                width,
                height,
                depth: depth.len(),
                rgb: rgb.len(),
            });
        }
        Ok(RgbdImage {
            width,
            height,
            depth,
            rgb,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Depth at an in-image pixel, metres (0 = no reading).
    #[inline]
    pub fn depth(&self, u: usize, v: usize) -> f32 {
        self.depth[v * self.width + u]
    }

    /// Whether pixel `(u, v)` has a usable depth reading.
    #[inline]
    pub fn has_depth(&self, u: usize, v: usize) -> bool {
        let d = self.depth(u, v);
        d > 0.0 && d.is_finite()
    }

    /// `(u, v)` of every pixel with a usable depth reading, row by row.
    pub fn valid_pixels(&self) -> Vec<(u16, u16)> {
        let mut out = Vec::new();
        for v in 0..self.height {
            for u in 0..self.width {
                if self.has_depth(u, v) {
                    out.push((u as u16, v as u16));
                }
            }
        }
        out
    }

    #[inline]
    fn clamp(&self, x: i32, y: i32) -> usize {
        let u = x.clamp(0, self.width as i32 - 1) as usize;
        let v = y.clamp(0, self.height as i32 - 1) as usize;
        v * self.width + u
    }

    /// Depth probed by a feature at a possibly out-of-image pixel: clamped to the border, and
    /// [`NO_READING_DEPTH_M`] where there is no reading.
    #[inline]
    pub fn probe_depth(&self, x: i32, y: i32) -> f32 {
        let d = self.depth[self.clamp(x, y)];
        if d > 0.0 && d.is_finite() {
            d
        } else {
            NO_READING_DEPTH_M
        }
    }

    /// Colour channel `c` (0..3) probed by a feature, clamped to the border.
    #[inline]
    pub fn probe_rgb(&self, x: i32, y: i32, c: u8) -> f32 {
        self.rgb[3 * self.clamp(x, y) + c as usize] as f32
    }
}

/// Pinhole model of the depth camera: focal lengths and principal point in pixels. Pixel
/// `(u, v)` is the integer index (column, row), as in the 7-Scenes convention `cx = 320` at 640
/// columns.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DepthCamera {
    /// Focal length along x, pixels.
    pub fx: f64,
    /// Focal length along y, pixels.
    pub fy: f64,
    /// Principal point x, pixels.
    pub cx: f64,
    /// Principal point y, pixels.
    pub cy: f64,
}

impl DepthCamera {
    /// The camera-space point (x right, y down, z forward, metres) seen at pixel `(u, v)` with
    /// depth `d` metres.
    #[inline]
    pub fn backproject(&self, u: f64, v: f64, d: f64) -> Vec3 {
        [(u - self.cx) * d / self.fx, (v - self.cy) * d / self.fy, d]
    }

    /// Focal lengths as `f32`, the scale the depth-adaptive features use.
    pub fn focal(&self) -> [f32; 2] {
        [self.fx as f32, self.fy as f32]
    }
}
