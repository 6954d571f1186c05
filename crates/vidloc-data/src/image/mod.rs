//! Decoding and preprocessing of colour and depth images into network input.
//!
//! * Decoding and image geometry come from `vidloc-image` (re-exported here, so that readers and
//!   the crates above name one module): [`load_rgb`], [`load_depth_m`] (PNG/JPEG colour into
//!   8-bit RGB, 16-bit depth PNG into metres, raw RobotCar images demosaiced by [`bayer`]),
//!   [`resize_shorter_side`], [`crop_origin`] and the crops.
//! * [`Normalization`], [`ColorJitter`], [`to_chw`]: the float tensor a network reads, `C×H×W`,
//!   channels `r g b` (+ `d`) in [`InputMode`] order.
//! * [`Preprocess`]: the whole chain for one frame, used where frames are not cached.

mod preprocess;
mod tensor;

pub use preprocess::{Preprocess, StoreSpec, StoredFrame, View, ViewDraw, frame_rng, load_frames_chw};
pub use tensor::{InputMode, Normalization, to_chw};
pub use vidloc_image::{
    ColorJitter, CropMode, DecodeError, DecodeLimits, DepthImage, ImageError, ImageHeader, JitterDraw,
    RgbImage, bayer, cover_size, crop_origin, depth_from_bytes_limited, depth_from_units, image_header,
    image_size, load_depth_m, load_depth_scaled, load_rgb, resize_depth_nearest, resize_rgb,
    resize_shorter_side, rgb_from_bytes, rgb_from_bytes_limited, verify_image,
};
