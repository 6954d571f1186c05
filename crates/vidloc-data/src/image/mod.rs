//! Decoding and preprocessing of colour and depth images into network input.
//!
//! * [`load_rgb`], [`load_depth_m`]: PNG/JPEG colour into 8-bit RGB, 16-bit depth PNG into metres
//!   (invalid → 0), with the file named in every error (an 8-bit PNG where 16-bit depth is
//!   expected is an error, not a silent rescale). Raw RobotCar camera images are demosaiced
//!   ([`bayer`]).
//! * [`resize_shorter_side`], [`crop_origin`] and the crops: geometry of the input.
//! * [`Normalization`], [`ColorJitter`], [`to_chw`]: the float tensor a network reads, `C×H×W`,
//!   channels `r g b` (+ `d`) in [`InputMode`] order.
//! * [`Preprocess`]: the whole chain for one frame, used where frames are not cached.

pub mod bayer;
mod colour;
mod decode;
mod geometry;
mod jitter;
mod preprocess;
mod tensor;

pub use colour::load_rgb;
pub use decode::{
    DecodeError, DecodeLimits, DepthImage, ImageHeader, RgbImage, depth_from_units, image_header,
    image_size, load_depth_m, load_depth_scaled, rgb_from_bytes, rgb_from_bytes_limited,
    verify_image,
};
pub use geometry::{
    CropMode, cover_size, crop_origin, resize_depth_nearest, resize_rgb, resize_shorter_side,
};
pub use jitter::{ColorJitter, JitterDraw};
pub use preprocess::{Preprocess, StoreSpec, StoredFrame, View, ViewDraw, frame_rng, load_frames_chw};
pub use tensor::{InputMode, Normalization, to_chw};
