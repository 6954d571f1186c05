//! The extension module `vidloc._native` (PyO3; compiled with the `python` feature only). Each
//! submodule wraps one part of the library; `python/vidloc/__init__.py` re-exports them with the
//! pure-Python conveniences (the `metrics` module, progress bars).

/// A new `dict` of `"key" => value` pairs (any values PyO3 converts); `?` on a failed insert.
macro_rules! py_dict {
    ($py:expr, $($key:literal => $value:expr),+ $(,)?) => {{
        let d = pyo3::types::PyDict::new($py);
        $(d.set_item($key, $value)?;)+
        d
    }};
}

mod app;
mod dataset;
mod errors;
mod estimate;
mod forest;
mod metrics;
mod numpy_io;
mod relocalizer;

use pyo3::prelude::*;

/// Rust allocations of the extension (frames, tensors) go through mimalloc, which keeps freed
/// pages for reuse (see the `mimalloc` entry of Cargo.toml); Python's own memory is untouched.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The compiled half of the `vidloc` package; import `vidloc`, not this.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("VidlocError", py.get_type::<errors::VidlocError>())?;
    m.add_class::<estimate::PyEstimate>()?;
    m.add_class::<relocalizer::PyRelocalizer>()?;
    m.add_class::<forest::PyForest>()?;
    m.add_class::<dataset::PyDataset>()?;
    m.add_class::<dataset::PySequence>()?;
    m.add_class::<dataset::PyFrame>()?;
    m.add_function(wrap_pyfunction!(metrics::pose_errors, m)?)?;
    m.add_function(wrap_pyfunction!(app::train, m)?)?;
    m.add_function(wrap_pyfunction!(app::evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(app::demo, m)?)?;
    Ok(())
}
