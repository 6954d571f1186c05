//! Image files into plain pixel buffers, and the image geometry the networks' input is cut with.
//! A crate of its own under the dataset readers, so that everything that touches pixels (dataset
//! readers, `vidloc predict`'s frame sources, the service's request decoder) decodes through one
//! place with one pixel limit.
//!
//! * [`load_rgb`], [`load_depth_m`], [`load_depth_scaled`]: PNG/JPEG colour into 8-bit RGB,
//!   16-bit depth PNG into metres (invalid → 0), with the file named in every error (an 8-bit PNG
//!   where 16-bit depth is expected is an error, not a silent rescale). Raw RobotCar camera images
//!   are demosaiced ([`bayer`]).
//! * [`DecodeLimits`]: the pixel limit every decode checks against the header before allocating.
//! * [`resize_shorter_side`], [`crop_origin`], [`resize_rgb`], [`resize_depth_nearest`]: geometry.
//! * [`ColorJitter`]: photometric augmentation for training.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

pub mod bayer;
mod colour;
mod decode;
mod error;
mod geometry;
mod jitter;

pub use colour::load_rgb;
pub use decode::{
    DecodeError, DecodeLimits, DepthImage, ImageHeader, RgbImage, depth_from_bytes_limited, depth_from_units,
    image_header, image_size, load_depth_m, load_depth_scaled, rgb_from_bytes, rgb_from_bytes_limited,
    verify_image,
};
pub use error::ImageError;
pub use geometry::{
    CropMode, cover_size, crop_origin, resize_depth_nearest, resize_rgb, resize_shorter_side,
};
pub use jitter::{ColorJitter, JitterDraw};
