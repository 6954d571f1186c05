//! The per-frame error table, one row per method and test frame, for spreadsheets and pandas:
//! `method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate` (errors empty when
//! the method gave no estimate).

use std::path::Path;

use crate::atomic::write_atomic;
use crate::{EvalError, MethodResult};

/// The CSV header line.
pub const ERRORS_CSV_HEADER: &str = "method,sequence,frame,timestamp,translation_m,rotation_deg,has_estimate";

/// Write the per-frame errors of every method, atomically.
pub fn write_errors_csv(path: &Path, methods: &[MethodResult]) -> Result<(), EvalError> {
    write_atomic(path, |w| {
        writeln!(w, "{ERRORS_CSV_HEADER}")?;
        for m in methods {
            for s in &m.sequences {
                for f in &s.frames {
                    let name = csv_field(&m.method);
                    let seq = csv_field(&s.sequence);
                    match f.error() {
                        Some(e) => writeln!(
                            w,
                            "{name},{seq},{},{:.6},{:.6},{:.6},true",
                            f.index, f.timestamp, e.translation_m, e.rotation_deg
                        )?,
                        None => writeln!(w, "{name},{seq},{},{:.6},,,false", f.index, f.timestamp)?,
                    }
                }
            }
        }
        Ok(())
    })
}

/// Quote a field if it holds a comma or a quote.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
