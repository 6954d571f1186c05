//! A file written line by line while a stream runs — each line flushed, so that `tail -f` and
//! other readers see every pose as soon as it exists — under `<name>.partial` until the stream
//! has ended, then renamed to its final name. A run that dies leaves only the `.partial` file,
//! which does not look complete.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::PredictError;

/// A file growing line by line under a `.partial` name.
pub struct GrowingFile {
    path: PathBuf,
    partial: PathBuf,
    writer: BufWriter<File>,
}

impl GrowingFile {
    /// Starts `<path>.partial` (truncating an old one).
    pub fn create(path: &Path) -> Result<GrowingFile, PredictError> {
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let file = File::create(&partial).map_err(|e| PredictError::io(&partial, e))?;
        Ok(GrowingFile {
            path: path.to_path_buf(),
            partial,
            writer: BufWriter::new(file),
        })
    }

    /// Appends `line` and a newline, and flushes.
    pub fn line(&mut self, line: &str) -> Result<(), PredictError> {
        writeln!(self.writer, "{line}")
            .and_then(|_| self.writer.flush())
            .map_err(|e| PredictError::io(&self.partial, e))
    }

    /// Syncs the file and gives it its final name.
    pub fn finish(mut self) -> Result<PathBuf, PredictError> {
        self.writer
            .flush()
            .map_err(|e| PredictError::io(&self.partial, e))?;
        self.writer
            .get_ref()
            .sync_all()
            .map_err(|e| PredictError::io(&self.partial, e))?;
        std::fs::rename(&self.partial, &self.path).map_err(|e| PredictError::io(&self.path, e))?;
        Ok(self.path)
    }
}
