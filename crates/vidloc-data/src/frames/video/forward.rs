//! A reader for the `mp4` crate's box parser that refuses to move backwards.
//!
//! Why: the parser loops over the boxes inside a container by reading a header and seeking to
//! `box start + size`; a child box of size 0 to 7 seeks back to (or before) the header it just
//! read, so the loop never ends — a mutated small file hung `vidloc predict` forever (found by the
//! `mp4-container` fuzz target). A well-formed file is parsed strictly front to back (every seek
//! goes to the end of a box), so a seek backwards means a box overruns or undercuts its size:
//! the read fails there, and the parser returns that error. Every step then moves forward, and
//! the parse ends within the file.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};

/// A buffered file that can only move forwards.
pub(super) struct ForwardOnly {
    inner: BufReader<File>,
    /// The logical position (what the parser sees).
    pos: u64,
}

impl ForwardOnly {
    pub(super) fn new(file: File) -> ForwardOnly {
        ForwardOnly {
            inner: BufReader::new(file),
            pos: 0,
        }
    }
}

impl Read for ForwardOnly {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
}

impl Seek for ForwardOnly {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
            SeekFrom::End(_) => None,
        };
        let backwards = || std::io::Error::other("a box overruns or undercuts its declared size");
        match target {
            Some(t) if t < self.pos => Err(backwards()),
            Some(t) => {
                // Forward within the buffer where it can (the parser asks for its position often).
                let step = i64::try_from(t - self.pos).map_err(|_| backwards())?;
                self.inner.seek_relative(step)?;
                self.pos = t;
                Ok(t)
            }
            None => {
                let t = self.inner.seek(to)?;
                if t < self.pos {
                    return Err(backwards());
                }
                self.pos = t;
                Ok(t)
            }
        }
    }

    fn stream_position(&mut self) -> std::io::Result<u64> {
        Ok(self.pos)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forwards_only() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        std::fs::write(&path, (0..=255u8).collect::<Vec<_>>()).unwrap();
        let mut r = ForwardOnly::new(File::open(&path).unwrap());
        let mut b = [0u8; 4];
        r.read_exact(&mut b).unwrap();
        assert_eq!(r.stream_position().unwrap(), 4);
        assert_eq!(r.seek(SeekFrom::Start(10)).unwrap(), 10);
        r.read_exact(&mut b).unwrap();
        assert_eq!(b, [10, 11, 12, 13]);
        assert_eq!(r.seek(SeekFrom::Current(2)).unwrap(), 16);
        assert!(r.seek(SeekFrom::Start(8)).is_err());
        assert!(r.seek(SeekFrom::Current(-1)).is_err());
        r.read_exact(&mut b).unwrap();
        assert_eq!(b, [16, 17, 18, 19], "a refused seek moves nothing");
    }
}
