//! Reading the small text files of the datasets: whole-file reads with the path in the error,
//! line numbering that survives CRLF and blank lines, and number parsing that names the line.

use std::path::Path;

use crate::DataError;

/// The file's contents as UTF-8.
pub fn read_to_string(path: &Path) -> Result<String, DataError> {
    let bytes = std::fs::read(path).map_err(|e| DataError::io(path, e))?;
    String::from_utf8(bytes).map_err(|_| DataError::file(path, "not UTF-8 text"))
}

/// The non-blank lines of `text` with their 1-based line numbers, trimmed (CR included).
/// Lines whose first non-blank character is `#` are skipped when `comments` is set.
pub fn content_lines(text: &str, comments: bool) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(move |(_, l)| !(l.is_empty() || comments && l.starts_with('#')))
}

/// Parses one whitespace-separated field as a finite `f64`.
pub fn parse_finite(path: &Path, line: usize, field: &str, what: &str) -> Result<f64, DataError> {
    let v: f64 = field
        .parse()
        .map_err(|_| DataError::line(path, line, format!("{what}: '{field}' is not a number")))?;
    if !v.is_finite() {
        return Err(DataError::line(
            path,
            line,
            format!("{what}: '{field}' is not finite"),
        ));
    }
    Ok(v)
}

/// Parses `fields` as finite numbers; `what` names the quantity in the error.
pub fn parse_all_finite(
    path: &Path,
    line: usize,
    fields: &[&str],
    what: &str,
) -> Result<Vec<f64>, DataError> {
    fields.iter().map(|f| parse_finite(path, line, f, what)).collect()
}
