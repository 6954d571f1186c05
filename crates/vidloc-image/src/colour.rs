//! The colour-frame loader every reader uses: a raw image of a RobotCar camera (recognised by its
//! directory) is demosaiced ([`super::bayer`]), any other PNG or JPEG decoded ([`super::decode`]).
//! (Here, above both, so that neither has to know the other.)

use std::path::Path;

use super::RgbImage;
use super::bayer::{BayerPattern, load_bayer};
use super::decode::load_plain_rgb;
use crate::ImageError;

/// Decodes a colour image (PNG or JPEG, any channel layout) into 8-bit RGB. A raw image of a
/// RobotCar camera (recognised by its directory, see [`super::bayer`]) is demosaiced.
pub fn load_rgb(path: &Path) -> Result<RgbImage, ImageError> {
    match BayerPattern::of_robotcar_path(path) {
        Some(pattern) => load_bayer(path, pattern),
        None => load_plain_rgb(path),
    }
}
