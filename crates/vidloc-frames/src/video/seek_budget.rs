//! A reader for the `mp4` crate's box parser that moves backwards only a few times.
//!
//! Why: the parser loops over the boxes inside a container by reading a header and seeking to
//! `box start + size`; a child box of size 0 to 7 seeks back to (or before) the header it just
//! read, so the loop never ends — a mutated small file hung `vidloc predict` forever (found by the
//! `mp4-container` fuzz target). A well-formed file is parsed front to back (every seek goes to
//! the end of a box), except that a QuickTime `meta` box without its version and flags (iPhone
//! `.mov` files) is read again from 8 bytes back, once per such box. So a file gets
//! [`BACKWARD_SEEKS`] backward seeks; after that a seek backwards fails, the parser returns the
//! error, and the parse ends within the file.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};

/// Backward seeks allowed per file: far more than the `meta` boxes of any real file.
pub(super) const BACKWARD_SEEKS: u32 = 256;

/// A buffered file that can move backwards [`BACKWARD_SEEKS`] times.
pub(super) struct SeekBudget {
    inner: BufReader<File>,
    /// The logical position (what the parser sees).
    pos: u64,
    backward_left: u32,
}

impl SeekBudget {
    pub(super) fn new(file: File) -> SeekBudget {
        SeekBudget {
            inner: BufReader::new(file),
            pos: 0,
            backward_left: BACKWARD_SEEKS,
        }
    }
}

impl Read for SeekBudget {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        self.pos += n as u64;
        Ok(n)
    }
}

impl Seek for SeekBudget {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        let target = match to {
            SeekFrom::Start(p) => Some(p),
            SeekFrom::Current(d) => self.pos.checked_add_signed(d),
            SeekFrom::End(_) => None,
        };
        let looping = || {
            std::io::Error::other(
                "the box structure loops (boxes that overrun or undercut their declared sizes)",
            )
        };
        match target {
            Some(t) if t >= self.pos => {
                // Forward within the buffer where it can (the parser asks for its position often).
                let step = i64::try_from(t - self.pos).map_err(|_| looping())?;
                self.inner.seek_relative(step)?;
                self.pos = t;
                Ok(t)
            }
            _ => {
                if self.backward_left == 0 {
                    return Err(looping());
                }
                let t = self.inner.seek(to)?;
                if t < self.pos {
                    self.backward_left -= 1;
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
    fn forwards_freely_backwards_a_few_times() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f");
        std::fs::write(&path, (0..=255u8).collect::<Vec<_>>()).unwrap();
        let mut r = SeekBudget::new(File::open(&path).unwrap());
        let mut b = [0u8; 4];
        r.read_exact(&mut b).unwrap();
        assert_eq!(r.stream_position().unwrap(), 4);
        assert_eq!(r.seek(SeekFrom::Start(10)).unwrap(), 10);
        r.read_exact(&mut b).unwrap();
        assert_eq!(b, [10, 11, 12, 13]);
        assert_eq!(r.seek(SeekFrom::Current(2)).unwrap(), 16);
        for _ in 0..BACKWARD_SEEKS {
            assert_eq!(r.seek(SeekFrom::Current(-8)).unwrap(), 8);
            r.read_exact(&mut [0u8; 8]).unwrap();
        }
        assert!(r.seek(SeekFrom::Start(8)).is_err());
        assert!(r.seek(SeekFrom::Current(-1)).is_err());
        r.read_exact(&mut b).unwrap();
        assert_eq!(b, [16, 17, 18, 19], "a refused seek moves nothing");
    }
}
