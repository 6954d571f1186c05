//! NumPy arrays in and out: shape and dtype checked by [`crate::arrays`] (a `ValueError` naming
//! the argument), the pixels copied once into vidloc's image types; results as new arrays.

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vidloc_data::image::{DepthImage, RgbImage};
use vidloc_geometry::Mat4;

use crate::arrays::{self, Expected};
use crate::py::errors::IntoPy;

/// The array behind `obj`, or a `ValueError` naming `argument` and what it takes.
fn untyped<'a, 'py>(
    argument: &str,
    expected: Expected,
    obj: &'a Bound<'py, PyAny>,
) -> PyResult<&'a Bound<'py, PyUntypedArray>> {
    obj.cast::<PyUntypedArray>().map_err(|_| {
        let kind = obj
            .get_type()
            .name()
            .map_or_else(|_| "?".to_string(), |n| n.to_string());
        // The check's own wording for what is expected.
        let expected = arrays::check(argument, expected, &[], "")
            .err()
            .map_or_else(String::new, |e| e.expected);
        PyValueError::new_err(format!(
            "{argument}: expected {expected}, got a {kind}, not a numpy.ndarray"
        ))
    })
}

fn dtype_name(a: &Bound<'_, PyUntypedArray>) -> String {
    a.dtype().to_string()
}

/// Copies a typed array's elements in row-major order (one `memcpy` when C-contiguous).
fn elements<T: numpy::Element + Copy, D: numpy::ndarray::Dimension>(
    a: &Bound<'_, numpy::PyArray<T, D>>,
) -> PyResult<Vec<T>> {
    let ro = a.try_readonly()?;
    Ok(match ro.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => ro.as_array().iter().copied().collect(),
    })
}

/// An `(H, W, 3)` `uint8` array as an RGB image.
pub fn rgb(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<RgbImage> {
    let a = untyped(argument, Expected::Rgb, obj)?;
    let (shape, dtype) = (a.shape().to_vec(), dtype_name(a));
    arrays::check(argument, Expected::Rgb, &shape, &dtype).py_err()?;
    let typed = a.cast::<PyArray3<u8>>()?;
    arrays::rgb_image(argument, &shape, elements(typed)?).py_err()
}

/// An `(H, W)` depth array: `uint16` millimetres or `float32` metres.
pub fn depth(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<DepthImage> {
    let a = untyped(argument, Expected::Depth, obj)?;
    let (shape, dtype) = (a.shape().to_vec(), dtype_name(a));
    arrays::check(argument, Expected::Depth, &shape, &dtype).py_err()?;
    if dtype == "uint16" {
        // Converted straight from NumPy's buffer when it is C-contiguous (no copy of the samples).
        let ro = a.cast::<PyArray2<u16>>()?.try_readonly()?;
        match ro.as_slice() {
            Ok(samples) => arrays::depth_from_millimetres(argument, &shape, samples),
            Err(_) => {
                let samples: Vec<u16> = ro.as_array().iter().copied().collect();
                arrays::depth_from_millimetres(argument, &shape, &samples)
            }
        }
        .py_err()
    } else {
        let typed = a.cast::<PyArray2<f32>>()?;
        arrays::depth_from_metres(argument, &shape, elements(typed)?).py_err()
    }
}

/// An `(N, 4, 4)` (or one `(4, 4)`) stack of matrices.
pub fn matrices(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Mat4>> {
    let a = untyped(argument, Expected::Poses, obj)?;
    let (shape, dtype) = (a.shape().to_vec(), dtype_name(a));
    arrays::check(argument, Expected::Poses, &shape, &dtype).py_err()?;
    let values: Vec<f64> = if dtype == "float64" {
        elements(a.cast::<numpy::PyArrayDyn<f64>>()?)?
    } else {
        elements(a.cast::<numpy::PyArrayDyn<f32>>()?)?
            .into_iter()
            .map(f64::from)
            .collect()
    };
    Ok(values.chunks_exact(16).map(crate::pose::matrix_of).collect())
}

/// A 4×4 matrix as a new `float64` array.
pub fn matrix_array<'py>(py: Python<'py>, m: &Mat4) -> Bound<'py, PyArray2<f64>> {
    let values: Vec<f64> = m.iter().flatten().copied().collect();
    Array2::from_shape_vec((4, 4), values)
        .expect("16 values")
        .into_pyarray(py)
}

/// Matrices as a new `(N, 4, 4)` `float64` array.
pub fn matrices_array<'py>(py: Python<'py>, ms: &[Mat4]) -> Bound<'py, PyArray3<f64>> {
    let values: Vec<f64> = ms.iter().flatten().flatten().copied().collect();
    Array3::from_shape_vec((ms.len(), 4, 4), values)
        .expect("16 values per matrix")
        .into_pyarray(py)
}

/// An RGB image as a new `(H, W, 3)` `uint8` array.
pub fn rgb_array(py: Python<'_>, img: RgbImage) -> Bound<'_, PyArray3<u8>> {
    Array3::from_shape_vec((img.height as usize, img.width as usize, 3), img.data)
        .expect("an RGB image holds H×W×3 bytes")
        .into_pyarray(py)
}

/// A depth map as a new `(H, W)` `float32` array of metres.
pub fn depth_array(py: Python<'_>, img: DepthImage) -> Bound<'_, PyArray2<f32>> {
    Array2::from_shape_vec((img.height as usize, img.width as usize), img.data)
        .expect("a depth map holds H×W values")
        .into_pyarray(py)
}
