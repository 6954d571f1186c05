//! CSV outputs of the evaluation: [`vidloc_data::csv_file`] (the workspace's one CSV writer),
//! its errors naming the file as [`EvalError`]s.

use std::path::Path;

pub use vidloc_data::csv_file::fixed;

use crate::EvalError;
use crate::atomic::write_atomic;

/// Write `header` and `rows` to `path` atomically.
pub fn write_csv<R, F>(path: &Path, header: &[&str], rows: R) -> Result<(), EvalError>
where
    R: IntoIterator<Item = Vec<F>>,
    F: AsRef<[u8]>,
{
    write_atomic(path, |w| vidloc_data::csv_file::write_rows(w, header, rows))
}
