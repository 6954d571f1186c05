//! Undistorting whole images: a remap table per camera and image size, built once.
//!
//! For every pixel `(u, v)` of the undistorted (pinhole) image, the table holds where it lies in
//! the distorted image: `K · distort(K⁻¹ (u, v, 1))`, the same `K` on both sides, which is what
//! `cv2.initUndistortRectifyMap(K, D, I, K, size)` computes and `cv2.undistort(img, K, D)` uses.
//! Colour is sampled bilinearly at 1/32 pixel (taps outside the image count as black, as
//! OpenCV's `BORDER_CONSTANT`), depth with the nearest sample (no reading where it falls outside): depth
//! values must not be blended across edges.
//!
//! Tables are shared: [`CameraLens::undistorter`] returns the one table of a camera at an image
//! size, building it the first time (a few milliseconds for 640×480), so that decoding a split
//! builds one table, not one per frame.

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use super::Distortion;
use crate::Intrinsics;
use crate::image::{DepthImage, RgbImage};

/// Subpixel positions per pixel of bilinear sampling (OpenCV's `INTER_TAB_SIZE`).
const SUBPIXELS: i64 = 32;

/// A source coordinate in 1/[`SUBPIXELS`] pixels, rounded (ties to even, as OpenCV's `cvRound`).
fn quantize(v: f32) -> i64 {
    (v as f64 * SUBPIXELS as f64).round_ties_even() as i64
}

/// Tables kept at most; a process that sees more cameras than this rebuilds some.
const MAX_SHARED_TABLES: usize = 16;

/// Why an image cannot be undistorted with a table.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LensError {
    /// The image is not of the size the table was built for.
    #[error("image is {found_width}x{found_height}, the undistortion table is for {width}x{height}")]
    Size {
        width: u32,
        height: u32,
        found_width: u32,
        found_height: u32,
    },
}

/// A camera: its pinhole intrinsics and its lens distortion.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraLens {
    /// The pinhole part, at the size the camera was calibrated at; also the camera of the
    /// undistorted frames.
    pub intrinsics: Intrinsics,
    pub distortion: Distortion,
}

/// The remap table of one camera at one image size.
#[derive(Debug, Clone, PartialEq)]
pub struct Undistorter {
    width: u32,
    height: u32,
    /// Per undistorted pixel, row-major: its position `(x, y)` in the distorted image, pixels.
    source: Vec<[f32; 2]>,
}

impl Undistorter {
    /// The table of `distortion` for images of `k`'s size, undistorted to `k` itself.
    pub fn new(distortion: &Distortion, k: &Intrinsics) -> Undistorter {
        let (w, h) = (k.width, k.height);
        let mut source = Vec::with_capacity(w as usize * h as usize);
        for v in 0..h {
            let y = (v as f64 - k.cy) / k.fy;
            for u in 0..w {
                let x = (u as f64 - k.cx) / k.fx;
                let [xd, yd] = distortion.distort([x, y]);
                source.push([(k.fx * xd + k.cx) as f32, (k.fy * yd + k.cy) as f32]);
            }
        }
        Undistorter {
            width: w,
            height: h,
            source,
        }
    }

    /// Width and height of the images it undistorts.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Where undistorted pixel `(u, v)` lies in the distorted image; `None` outside the image.
    pub fn source(&self, u: u32, v: u32) -> Option<[f32; 2]> {
        (u < self.width && v < self.height)
            .then(|| self.source[v as usize * self.width as usize + u as usize])
    }

    fn check(&self, width: u32, height: u32) -> Result<(), LensError> {
        if (width, height) == (self.width, self.height) {
            Ok(())
        } else {
            Err(LensError::Size {
                width: self.width,
                height: self.height,
                found_width: width,
                found_height: height,
            })
        }
    }

    /// The undistorted colour image: bilinear, black where the source falls outside.
    pub fn rgb(&self, img: &RgbImage) -> Result<RgbImage, LensError> {
        self.check(img.width, img.height)?;
        let (w, h) = (img.width as i64, img.height as i64);
        let mut data = Vec::with_capacity(img.data.len());
        let tap = |x: i64, y: i64, c: usize| -> f32 {
            if x < 0 || y < 0 || x >= w || y >= h {
                0.0
            } else {
                img.data[(y * w + x) as usize * 3 + c] as f32
            }
        };
        for &[sx, sy] in &self.source {
            // Positions to 1/32 pixel, as OpenCV's remap (its `INTER_TAB_SIZE`), so that the two
            // agree within a grey level even where black meets the image at the border.
            let (qx, qy) = (quantize(sx), quantize(sy));
            let (x0, y0) = (qx.div_euclid(SUBPIXELS), qy.div_euclid(SUBPIXELS));
            let ax = qx.rem_euclid(SUBPIXELS) as f32 / SUBPIXELS as f32;
            let ay = qy.rem_euclid(SUBPIXELS) as f32 / SUBPIXELS as f32;
            for c in 0..3 {
                let top = (1.0 - ax) * tap(x0, y0, c) + ax * tap(x0 + 1, y0, c);
                let bottom = (1.0 - ax) * tap(x0, y0 + 1, c) + ax * tap(x0 + 1, y0 + 1, c);
                let v = (1.0 - ay) * top + ay * bottom;
                data.push(v.round().clamp(0.0, 255.0) as u8);
            }
        }
        Ok(RgbImage {
            width: img.width,
            height: img.height,
            data,
        })
    }

    /// The undistorted depth map: the nearest sample (ties to even, as OpenCV rounds), 0 (no
    /// reading) where it falls outside.
    pub fn depth(&self, img: &DepthImage) -> Result<DepthImage, LensError> {
        self.check(img.width, img.height)?;
        let (w, h) = (img.width as i64, img.height as i64);
        let data = self
            .source
            .iter()
            .map(|&[sx, sy]| {
                let (x, y) = (sx.round_ties_even() as i64, sy.round_ties_even() as i64);
                if x < 0 || y < 0 || x >= w || y >= h {
                    0.0
                } else {
                    img.data[(y * w + x) as usize]
                }
            })
            .collect();
        Ok(DepthImage {
            width: img.width,
            height: img.height,
            data,
        })
    }
}

/// The shared tables, by camera and size.
type Tables = HashMap<String, Arc<OnceLock<Arc<Undistorter>>>>;

fn tables() -> &'static Mutex<Tables> {
    static TABLES: OnceLock<Mutex<Tables>> = OnceLock::new();
    TABLES.get_or_init(|| Mutex::new(HashMap::new()))
}

impl CameraLens {
    /// Writes the camera as JSON, atomically (a trained run's `lens.json`).
    pub fn save(&self, path: &std::path::Path) -> Result<(), crate::DataError> {
        let json =
            serde_json::to_string_pretty(self).map_err(|e| crate::DataError::file(path, e.to_string()))?;
        crate::atomic::write_bytes_atomic(path, json.as_bytes())
    }

    /// Reads a camera written by [`CameraLens::save`]; errors name the file (and line).
    pub fn load(path: &std::path::Path) -> Result<CameraLens, crate::DataError> {
        let text = crate::text::read_to_string(path)?;
        serde_json::from_str(&text)
            .map_err(|e| crate::DataError::line(path, e.line().max(1), format!("not a camera lens: {e}")))
    }

    /// The camera at images of `width × height` (intrinsics scaled, see
    /// [`Intrinsics::scaled_to`]; the distortion acts on normalized coordinates and is unchanged).
    pub fn intrinsics_at(&self, width: u32, height: u32) -> Intrinsics {
        if (width, height) == (self.intrinsics.width, self.intrinsics.height) {
            self.intrinsics
        } else {
            self.intrinsics.scaled_to(width, height)
        }
    }

    /// The table for images of `width × height`, shared by every caller in the process: built the
    /// first time it is asked for (by one thread; others wait for it), then reused.
    pub fn undistorter(&self, width: u32, height: u32) -> Arc<Undistorter> {
        let k = self.intrinsics_at(width, height);
        // `{:?}` of an f64 round-trips, so equal keys are equal cameras.
        let key = format!("{k:?} {:?}", self.distortion);
        let cell = {
            let mut map = tables().lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            if map.len() >= MAX_SHARED_TABLES && !map.contains_key(&key) {
                map.clear();
            }
            Arc::clone(map.entry(key).or_default())
        };
        Arc::clone(cell.get_or_init(|| Arc::new(Undistorter::new(&self.distortion, &k))))
    }

    /// `img` undistorted to this camera's pinhole intrinsics (at the image's size).
    pub fn undistort_rgb(&self, img: &RgbImage) -> RgbImage {
        let table = self.undistorter(img.width, img.height);
        // The table is built for the image's own size, so the sizes match.
        table.rgb(img).unwrap_or_else(|_| img.clone())
    }

    /// Whether a `width × height` image can come from this camera: the aspect ratio of its
    /// intrinsics' image (within 1 %). An image of another aspect ratio is another camera, or
    /// this one turned, and undistorting it with this lens would be wrong.
    pub fn fits(&self, width: u32, height: u32) -> bool {
        let (w, h) = (self.intrinsics.width as f64, self.intrinsics.height as f64);
        (width as f64 * h / (height as f64 * w) - 1.0).abs() < 0.01
    }

    /// `img` undistorted where it [`fits`](Self::fits) this camera, else as it is (new frames of
    /// a trained run's camera: prediction and serving).
    pub fn undistort_rgb_if_fits(&self, img: RgbImage) -> RgbImage {
        if self.fits(img.width, img.height) {
            self.undistort_rgb(&img)
        } else {
            img
        }
    }

    /// [`CameraLens::undistort_rgb_if_fits`] for a depth map.
    pub fn undistort_depth_if_fits(&self, img: DepthImage) -> DepthImage {
        if self.fits(img.width, img.height) {
            self.undistort_depth(&img)
        } else {
            img
        }
    }

    /// `img` undistorted with the nearest sample (a depth map registered to the colour camera).
    pub fn undistort_depth(&self, img: &DepthImage) -> DepthImage {
        let table = self.undistorter(img.width, img.height);
        table.depth(img).unwrap_or_else(|_| img.clone())
    }
}
