//! Reading the JSON golden files written by `tests/golden/make_*.py`: each tensor is stored as
//! `{"shape": [...], "data": [... row-major ...]}` under its PyTorch name.

use burn::prelude::*;
use serde_json::Value;

/// A parsed golden file.
pub struct Golden {
    root: Value,
}

impl Golden {
    /// Reads `tests/golden/<name>` of this crate.
    pub fn open(name: &str) -> Golden {
        let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
        Golden {
            root: serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}")),
        }
    }

    /// The shape and row-major values of tensor `key`.
    pub fn raw(&self, key: &str) -> (Vec<usize>, Vec<f32>) {
        let entry = self
            .root
            .get(key)
            .unwrap_or_else(|| panic!("golden has no {key}"));
        let shape = entry["shape"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_u64().unwrap() as usize)
            .collect();
        let data = entry["data"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap() as f32)
            .collect();
        (shape, data)
    }

    /// Tensor `key` on `device`.
    pub fn tensor<const D: usize>(&self, key: &str, device: &Device) -> Tensor<D> {
        let (shape, data) = self.raw(key);
        assert_eq!(shape.len(), D, "{key} has rank {}", shape.len());
        Tensor::from_data(TensorData::new(data, shape), device)
    }

    /// Scalar `key`.
    pub fn scalar(&self, key: &str) -> f64 {
        self.root[key]
            .as_f64()
            .unwrap_or_else(|| panic!("golden has no scalar {key}"))
    }
}

/// Asserts that `actual` equals golden tensor `key` element-wise within `tol` (absolute).
pub fn assert_close(golden: &Golden, key: &str, actual: Vec<f32>, actual_shape: &[usize], tol: f32) {
    let (shape, expected) = golden.raw(key);
    assert_eq!(shape, actual_shape, "{key}: shape");
    let worst = expected
        .iter()
        .zip(&actual)
        .map(|(e, a)| (e - a).abs())
        .fold(0.0f32, f32::max);
    assert!(worst <= tol, "{key}: max |difference| {worst:e} > {tol:e}");
}

/// The values and shape of a tensor.
pub fn values<const D: usize>(t: Tensor<D>) -> (Vec<f32>, Vec<usize>) {
    let dims = t.dims().to_vec();
    (t.try_into_vec_as::<f32>().unwrap(), dims)
}
