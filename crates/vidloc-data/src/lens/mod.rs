//! Lens distortion of own captures (COLMAP `cameras.txt`, `transforms.json`), and its removal.
//!
//! A learned relocalizer sees pixels, so frames of a distorted lens are brought to the pinhole
//! camera of their intrinsics once, when they are decoded: every consumer (the frame cache,
//! prediction, `vidloc predict` on a dataset sequence) then sees one pinhole geometry, the one
//! that [`crate::Dataset::color_intrinsics`] describes.
//!
//! * [`Distortion`] (in `vidloc-geometry`, [`vidloc_geometry::lens`]): the models COLMAP and nerfstudio write, with OpenCV's
//!   formulas: distorting a normalized point and undistorting one iteratively, as
//!   `cv2.undistortPoints` / `cv2.fisheye.undistortPoints` do.
//! * [`Undistorter`] ([`remap`]): the remap table of one camera at one image size, built once and
//!   shared ([`CameraLens::undistorter`]); it does what `cv2.undistort(img, K, D)` does (new
//!   camera matrix = `K`, bilinear, black where the source falls outside), and nearest for depth.
//! * Which lens a frame was taken with travels with its sequence ([`crate::Sequence::lens`]), so
//!   code that decodes the frames of a sequence without its dataset (prediction) undistorts too.
//!
//! Golden values: `tests/golden/undistort_golden.py` (OpenCV) writes the JSON that
//! `tests/lens.rs` compares against.

pub mod remap;

pub use remap::{CameraLens, LensError, Undistorter};
pub use vidloc_geometry::lens::Distortion;
