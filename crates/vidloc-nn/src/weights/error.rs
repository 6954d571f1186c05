//! Errors from reading pretrained weights; every message names the file.

use std::path::PathBuf;

use thiserror::Error;

/// How many names a mismatch message lists before summarising the rest as a count.
const LISTED_NAMES: usize = 12;

fn list(names: &[String]) -> String {
    let shown: Vec<&str> = names.iter().take(LISTED_NAMES).map(String::as_str).collect();
    let more = names.len().saturating_sub(LISTED_NAMES);
    if more > 0 {
        format!("{} … and {more} more", shown.join(", "))
    } else {
        shown.join(", ")
    }
}

/// What disagrees between a weight file and the network it is loaded into.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mismatch {
    /// Parameters the network needs that the file lacks.
    pub missing: Vec<String>,
    /// Tensors in the file that the network has no place for (after the ignore rules).
    pub unexpected: Vec<String>,
    /// `name: file [..] vs network [..]` for tensors present in both with different shapes.
    pub shapes: Vec<String>,
}

impl Mismatch {
    pub fn is_empty(&self) -> bool {
        self.missing.is_empty() && self.unexpected.is_empty() && self.shapes.is_empty()
    }
}

impl std::fmt::Display for Mismatch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut parts = Vec::new();
        if !self.missing.is_empty() {
            parts.push(format!(
                "{} missing ({})",
                self.missing.len(),
                list(&self.missing)
            ));
        }
        if !self.unexpected.is_empty() {
            parts.push(format!(
                "{} unexpected ({})",
                self.unexpected.len(),
                list(&self.unexpected)
            ));
        }
        if !self.shapes.is_empty() {
            parts.push(format!(
                "{} shape mismatches ({})",
                self.shapes.len(),
                list(&self.shapes)
            ));
        }
        f.write_str(&parts.join("; "))
    }
}

#[derive(Debug, Error)]
pub enum WeightsError {
    #[error("{path}: cannot read weights: {message}", path = path.display())]
    Read { path: PathBuf, message: String },
    #[error("{path}: tensor {name} has dtype {dtype}, expected a float type", path = path.display())]
    Dtype {
        path: PathBuf,
        name: String,
        dtype: String,
    },
    #[error("{path}: weights do not fit the {network}: {mismatch}", path = path.display())]
    Mismatch {
        path: PathBuf,
        network: String,
        mismatch: Mismatch,
    },
}
