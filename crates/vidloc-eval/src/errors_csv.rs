//! The per-frame error table, one row per method and test frame, for spreadsheets and pandas:
//! `method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate` (errors empty when
//! the method gave no estimate).

use std::path::Path;

use crate::csv_file::{fixed, write_csv};
use crate::{EvalError, MethodResult};

/// The CSV header line.
pub const ERRORS_CSV_HEADER: &str = "method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate";

/// Write the per-frame errors of every method, atomically.
pub fn write_errors_csv(path: &Path, methods: &[MethodResult]) -> Result<(), EvalError> {
    let header: Vec<&str> = ERRORS_CSV_HEADER.split(',').collect();
    let rows = methods.iter().flat_map(|m| {
        m.sequences.iter().flat_map(move |s| {
            s.frames.iter().map(move |f| {
                let e = f.error();
                vec![
                    m.method.clone(),
                    s.sequence.clone(),
                    f.index.to_string(),
                    format!("{:.6}", f.timestamp),
                    fixed(e.map(|e| e.translation_m), 6),
                    fixed(e.map(|e| e.rotation_deg), 6),
                    e.is_some().to_string(),
                ]
            })
        })
    });
    write_csv(path, &header, rows)
}
