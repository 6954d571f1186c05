//! What the bindings accept as images, checked before anything is copied: `H×W×3` `uint8` colour,
//! `H×W` depth as `uint16` millimetres (the 7-Scenes/Kinect PNG convention) or `float32` metres,
//! `N×4×4` pose stacks. A wrong array is refused with a message naming the argument, the shape and
//! dtype expected and those given (Python raises it as `ValueError`).

use vidloc_data::image::{DepthImage, RgbImage, depth_from_units};

/// Depth samples per metre of a `uint16` depth array (millimetres).
pub const DEPTH_UNITS_PER_METRE: f64 = 1000.0;

/// An array of the wrong shape or dtype.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{argument}: expected {expected}, got an array of shape {} and dtype {dtype}", shape_text(.shape))]
pub struct ArrayError {
    /// The argument's name.
    pub argument: String,
    /// What it must be (`a (H, W, 3) array of dtype uint8`).
    pub expected: String,
    pub shape: Vec<usize>,
    pub dtype: String,
}

/// A shape as NumPy prints it: `(480, 640, 3)`, `(5,)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The kinds of array the bindings take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expected {
    /// `(H, W, 3)` `uint8`.
    Rgb,
    /// `(H, W)` `uint16` (millimetres) or `float32` (metres).
    Depth,
    /// `(N, 4, 4)` or `(4, 4)` `float64`/`float32` camera-to-world matrices.
    Poses,
}

impl Expected {
    fn text(self) -> &'static str {
        match self {
            Expected::Rgb => "a (H, W, 3) array of dtype uint8 (RGB)",
            Expected::Depth => "a (H, W) array of dtype uint16 (millimetres) or float32 (metres)",
            Expected::Poses => "an (N, 4, 4) or (4, 4) array of dtype float64 or float32 (camera-to-world)",
        }
    }

    fn accepts(self, shape: &[usize], dtype: &str) -> bool {
        match self {
            Expected::Rgb => dtype == "uint8" && matches!(shape, [h, w, 3] if *h > 0 && *w > 0),
            Expected::Depth => {
                matches!(dtype, "uint16" | "float32") && matches!(shape, [h, w] if *h > 0 && *w > 0)
            }
            Expected::Poses => matches!(dtype, "float64" | "float32") && matches!(shape, [_, 4, 4] | [4, 4]),
        }
    }
}

/// Checks an array's shape and dtype (NumPy's dtype name) against what `argument` takes.
pub fn check(argument: &str, expected: Expected, shape: &[usize], dtype: &str) -> Result<(), ArrayError> {
    if expected.accepts(shape, dtype) {
        return Ok(());
    }
    Err(ArrayError {
        argument: argument.to_string(),
        expected: expected.text().to_string(),
        shape: shape.to_vec(),
        dtype: dtype.to_string(),
    })
}

/// An image's width and height from a checked `(H, W, …)` shape, or the error when it is over
/// `u32` pixels a side.
fn size(argument: &str, expected: Expected, shape: &[usize], dtype: &str) -> Result<(u32, u32), ArrayError> {
    match (u32::try_from(shape[1]), u32::try_from(shape[0])) {
        (Ok(w), Ok(h)) => Ok((w, h)),
        _ => Err(ArrayError {
            argument: argument.to_string(),
            expected: format!("{} of at most {} pixels a side", expected.text(), u32::MAX),
            shape: shape.to_vec(),
            dtype: dtype.to_string(),
        }),
    }
}

/// A colour image from a checked `(H, W, 3)` `uint8` array's bytes in row-major order.
pub fn rgb_image(argument: &str, shape: &[usize], data: Vec<u8>) -> Result<RgbImage, ArrayError> {
    check(argument, Expected::Rgb, shape, "uint8")?;
    let (width, height) = size(argument, Expected::Rgb, shape, "uint8")?;
    debug_assert_eq!(data.len(), shape.iter().product::<usize>());
    Ok(RgbImage { width, height, data })
}

/// A depth map from a checked `(H, W)` `uint16` array in millimetres: the conversion of depth
/// PNGs ([`depth_from_units`]; 0 and 65535 mean no reading), so an array of a PNG's samples gives
/// the metres `vidloc predict` reads from the PNG.
pub fn depth_from_millimetres(
    argument: &str,
    shape: &[usize],
    data: &[u16],
) -> Result<DepthImage, ArrayError> {
    check(argument, Expected::Depth, shape, "uint16")?;
    let (width, height) = size(argument, Expected::Depth, shape, "uint16")?;
    Ok(depth_from_units(
        width,
        height,
        data.iter().copied(),
        DEPTH_UNITS_PER_METRE,
    ))
}

/// A depth map from a checked `(H, W)` `float32` array in metres; NaN, infinite and non-positive
/// values (the "no reading" of ROS depth images) become 0, vidloc's "no reading".
pub fn depth_from_metres(
    argument: &str,
    shape: &[usize],
    mut data: Vec<f32>,
) -> Result<DepthImage, ArrayError> {
    check(argument, Expected::Depth, shape, "float32")?;
    let (width, height) = size(argument, Expected::Depth, shape, "float32")?;
    for d in &mut data {
        if !(d.is_finite() && *d > 0.0) {
            *d = 0.0;
        }
    }
    Ok(DepthImage { width, height, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrong_array_is_named_with_what_was_expected_and_given() {
        let e = check("rgb", Expected::Rgb, &[48, 64], "uint8").unwrap_err();
        assert_eq!(
            e.to_string(),
            "rgb: expected a (H, W, 3) array of dtype uint8 (RGB), got an array of shape (48, 64) and dtype uint8"
        );
        let e = check("depth", Expected::Depth, &[48, 64], "float64").unwrap_err();
        assert!(e.to_string().contains("dtype float64"), "{e}");
        assert!(
            e.to_string()
                .starts_with("depth: expected a (H, W) array of dtype uint16"),
            "{e}"
        );
        assert!(
            check("rgb", Expected::Rgb, &[0, 64, 3], "uint8").is_err(),
            "empty image"
        );
        assert!(
            check("rgb", Expected::Rgb, &[48, 64, 4], "uint8").is_err(),
            "RGBA"
        );
        assert!(check("estimates", Expected::Poses, &[7, 4, 4], "float64").is_ok());
        assert!(check("estimates", Expected::Poses, &[4, 4], "float32").is_ok());
        assert!(check("estimates", Expected::Poses, &[7, 3, 4], "float64").is_err());
        assert_eq!(shape_text(&[5]), "(5,)");
    }

    #[test]
    fn millimetre_depth_is_the_png_conversion_and_metres_lose_their_invalid_values() {
        let d = depth_from_millimetres("depth", &[1, 4], &[0, 1000, 1234, 65535]).unwrap();
        assert_eq!((d.width, d.height), (4, 1));
        assert_eq!(d.data, vec![0.0, 1.0, (1234.0f64 / 1000.0) as f32, 0.0]);
        let m = depth_from_metres("depth", &[2, 2], vec![1.5, f32::NAN, -1.0, f32::INFINITY]).unwrap();
        assert_eq!(m.data, vec![1.5, 0.0, 0.0, 0.0]);
        let rgb = rgb_image("rgb", &[1, 2, 3], vec![1, 2, 3, 4, 5, 6]).unwrap();
        assert_eq!((rgb.width, rgb.height), (2, 1));
    }
}
