//! Frames from a byte stream (standard input): concatenated PNG or JPEG files, as `ffmpeg -f
//! image2pipe` writes them, or raw 8-bit RGB frames of a known size (`ffmpeg -f rawvideo
//! -pix_fmt rgb24`).
//!
//! Images are cut out of the stream by their own structure — PNG chunks up to `IEND`, JPEG
//! segments and entropy-coded data up to `EOI` — so nothing but the images themselves is
//! needed between them. A stream that ends inside an image is an error naming the frame; one
//! that ends between images ends the source.

use std::io::{BufRead, ErrorKind, Read};
use std::path::Path;

use super::{FrameSource, SourceFrame, SourceKind, SourceOptions, fps};
use vidloc_data::DataError;
use vidloc_data::image::{DecodeError, RgbImage, rgb_from_bytes};

/// What errors about the stream name as their file.
pub const STDIN_NAME: &str = "<stdin>";

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// Why the byte stream holds no complete next frame.
#[derive(Debug, thiserror::Error)]
pub enum StreamError {
    /// Reading the stream failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The stream ended inside an image (the part named).
    #[error("stream ended inside a {0} (truncated image)")]
    Truncated(&'static str),
    /// The stream ended inside a raw frame.
    #[error("stream ended after {filled} of the {size} bytes of a {width}x{height} RGB frame")]
    TruncatedRaw {
        filled: usize,
        size: usize,
        width: u32,
        height: u32,
    },
    /// The image's structure is broken (the reason).
    #[error("{0}")]
    Malformed(&'static str),
    /// The next byte begins no image format read here.
    #[error("starts with byte 0x{0:02x}, which begins neither a PNG nor a JPEG (use --raw WxH for raw RGB)")]
    UnknownStart(u8),
    /// The image was cut out whole but does not decode.
    #[error(transparent)]
    Decode(#[from] DecodeError),
}

fn stream_error(frame: usize, reason: impl std::fmt::Display) -> DataError {
    DataError::file(Path::new(STDIN_NAME), format!("frame {frame}: {reason}"))
}

/// A source reading frames from `reader` until it ends (timestamps `index / fps`).
pub fn from_reader<R: BufRead + Send + 'static>(
    mut reader: R,
    options: &SourceOptions,
) -> Result<FrameSource, DataError> {
    let fps = fps(options)?;
    let raw = options.raw;
    if let Some((w, h)) = raw
        && (w == 0 || h == 0)
    {
        return Err(DataError::Clip {
            what: "--raw".into(),
            reason: format!("frame size {w}x{h} must be positive"),
        });
    }
    let mut index = 0;
    let mut done = false;
    let iter = std::iter::from_fn(move || {
        if done {
            return None;
        }
        let rgb = match raw {
            Some((width, height)) => next_raw(&mut reader, width, height),
            None => {
                next_image(&mut reader).and_then(|bytes| bytes.map(|b| Ok(rgb_from_bytes(&b)?)).transpose())
            }
        };
        let result = match rgb {
            Ok(None) => {
                done = true;
                return None;
            }
            Ok(Some(rgb)) => Ok(SourceFrame {
                index,
                timestamp: index as f64 / fps,
                name: format!("stdin frame {index}"),
                rgb: Some(rgb),
                depth: None,
                truth: None,
            }),
            Err(e) => {
                done = true;
                Err(stream_error(index, e))
            }
        };
        index += 1;
        Some(result)
    });
    Ok(FrameSource {
        kind: SourceKind::Stdin,
        description: match raw {
            Some((w, h)) => format!("standard input (raw RGB {w}x{h})"),
            None => "standard input (PNG/JPEG stream)".into(),
        },
        sequence: None,
        frames: Box::new(iter),
        len: None,
    })
}

/// The next raw `width × height` RGB frame; `None` at a clean end of the stream.
fn next_raw(reader: &mut impl Read, width: u32, height: u32) -> Result<Option<RgbImage>, StreamError> {
    let size = width as usize * height as usize * 3;
    let mut data = vec![0u8; size];
    let mut filled = 0;
    while filled < size {
        match reader.read(&mut data[filled..]) {
            Ok(0) if filled == 0 => return Ok(None),
            Ok(0) => {
                return Err(StreamError::TruncatedRaw {
                    filled,
                    size,
                    width,
                    height,
                });
            }
            Ok(n) => filled += n,
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => return Err(e.into()),
        }
    }
    Ok(Some(RgbImage { width, height, data }))
}

/// The bytes of the next PNG or JPEG file in the stream; `None` at a clean end.
pub fn next_image(reader: &mut impl BufRead) -> Result<Option<Vec<u8>>, StreamError> {
    let first = match reader.fill_buf() {
        Ok([]) => return Ok(None),
        Ok(buf) => buf[0],
        Err(e) => return Err(e.into()),
    };
    let mut out = Vec::new();
    match first {
        0x89 => read_png(reader, &mut out)?,
        0xFF => read_jpeg(reader, &mut out)?,
        b => {
            return Err(StreamError::UnknownStart(b));
        }
    }
    Ok(Some(out))
}

/// Appends the next `n` bytes of `reader` to `out`. The buffer grows with the bytes that
/// arrive, not by `n` up front: a corrupt chunk length (up to 2^31) in a few bytes of input must
/// not make the reader allocate and zero gigabytes (found by `vidloc-fuzz frame-stream`).
fn take(reader: &mut impl Read, n: usize, out: &mut Vec<u8>, what: &'static str) -> Result<(), StreamError> {
    let got = reader.by_ref().take(n as u64).read_to_end(out)?;
    if got < n {
        return Err(StreamError::Truncated(what));
    }
    Ok(())
}

fn read_png(reader: &mut impl Read, out: &mut Vec<u8>) -> Result<(), StreamError> {
    take(reader, 8, out, "PNG signature")?;
    if out[..8] != PNG_SIGNATURE {
        return Err(StreamError::Malformed("bad PNG signature"));
    }
    loop {
        let at = out.len();
        take(reader, 8, out, "PNG chunk header")?;
        let len = u32::from_be_bytes(out[at..at + 4].try_into().expect("4 bytes")) as usize;
        let kind: [u8; 4] = out[at + 4..at + 8].try_into().expect("4 bytes");
        if len > 1 << 31 {
            return Err(StreamError::Malformed("PNG chunk longer than 2^31 bytes"));
        }
        take(reader, len + 4, out, "PNG chunk")?;
        if &kind == b"IEND" {
            return Ok(());
        }
    }
}

fn byte(reader: &mut impl Read, out: &mut Vec<u8>) -> Result<u8, StreamError> {
    take(reader, 1, out, "JPEG")?;
    Ok(out[out.len() - 1])
}

fn read_jpeg(reader: &mut impl Read, out: &mut Vec<u8>) -> Result<(), StreamError> {
    take(reader, 2, out, "JPEG")?;
    if out[..2] != [0xFF, 0xD8] {
        return Err(StreamError::Malformed("bad JPEG start-of-image marker"));
    }
    // `pending`: a marker byte already read (after 0xFF) while scanning entropy-coded data.
    let mut pending: Option<u8> = None;
    loop {
        let marker = match pending.take() {
            Some(m) => m,
            None => {
                if byte(reader, out)? != 0xFF {
                    return Err(StreamError::Malformed(
                        "JPEG segment does not start with a marker",
                    ));
                }
                let mut m = byte(reader, out)?;
                while m == 0xFF {
                    m = byte(reader, out)?;
                }
                m
            }
        };
        match marker {
            0xD9 => return Ok(()),
            0x01 | 0xD0..=0xD7 => continue,
            _ => {}
        }
        let at = out.len();
        take(reader, 2, out, "JPEG segment length")?;
        let len = u16::from_be_bytes([out[at], out[at + 1]]) as usize;
        if len < 2 {
            return Err(StreamError::Malformed("bad JPEG segment length"));
        }
        take(reader, len - 2, out, "JPEG segment")?;
        if marker == 0xDA {
            // Entropy-coded data up to the next marker that is neither a stuffed 0xFF00 nor a
            // restart marker.
            loop {
                if byte(reader, out)? != 0xFF {
                    continue;
                }
                let mut m = byte(reader, out)?;
                while m == 0xFF {
                    m = byte(reader, out)?;
                }
                if m != 0x00 && !(0xD0..=0xD7).contains(&m) {
                    pending = Some(m);
                    break;
                }
            }
        }
    }
}
