//! The one CSV writer of vidloc: the `csv` crate (RFC 4180 quoting: a field with a comma, quote
//! or line break is quoted, quotes doubled) over the atomic writer. Callers format their numbers
//! (each file documents its precision) and hand over rows of text fields. (`vidloc-eval`'s
//! outputs and the RobotCar tables the street generator writes go through it.)

use std::io::Write;
use std::path::Path;

use crate::DataError;
use crate::atomic::write_atomic;

/// Writes `header` and `rows` as CSV into `w`.
pub fn write_rows<R, F>(w: &mut dyn Write, header: &[&str], rows: R) -> std::io::Result<()>
where
    R: IntoIterator<Item = Vec<F>>,
    F: AsRef<[u8]>,
{
    let mut out = csv::Writer::from_writer(w);
    out.write_record(header)?;
    for row in rows {
        out.write_record(&row)?;
    }
    out.flush()
}

/// Writes `header` and `rows` to `path` atomically.
pub fn write_csv<R, F>(path: &Path, header: &[&str], rows: R) -> Result<(), DataError>
where
    R: IntoIterator<Item = Vec<F>>,
    F: AsRef<[u8]>,
{
    write_atomic(path, |w| write_rows(w, header, rows))
}

/// `v` with `decimals` digits, or an empty field for `None`.
pub fn fixed(v: Option<f64>, decimals: usize) -> String {
    v.map(|v| format!("{v:.decimals$}")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_needed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.csv");
        let rows = vec![vec!["plain", "a,b", "say \"hi\"", "two\nlines"]];
        write_csv(&path, &["w", "x", "y", "z"], rows).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "w,x,y,z\nplain,\"a,b\",\"say \"\"hi\"\"\",\"two\nlines\"\n");
    }
}
