//! Finding and rewriting boxes of an MP4 file in memory, and the two hostile files of issue #23
//! built from a valid one: what the tests (of this crate and the CLI) and the fuzz harness use to
//! make broken MP4s without shipping binary fixtures. Not needed to read video.
//!
//! Only the box tree is understood: a box is a 32-bit big-endian size (the whole box, header
//! included), a four-character type and the payload; the container boxes of the sample tables'
//! path (`moov/trak/mdia/minf/stbl`, …) hold boxes. 64-bit (`size == 1`) and to-the-end
//! (`size == 0`) boxes end the walk.

use std::ops::Range;

/// Boxes whose payload is a sequence of boxes.
const CONTAINERS: [&[u8; 4]; 11] = [
    b"moov", b"trak", b"mdia", b"minf", b"stbl", b"edts", b"dinf", b"udta", b"mvex", b"moof", b"traf",
];

/// One box: where it is in the file, and the containers it is nested in (outermost first).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoxSpan {
    pub kind: [u8; 4],
    /// The whole box, header included.
    pub range: Range<usize>,
    /// The start offsets of the boxes holding it.
    pub parents: Vec<usize>,
}

/// Every box of `bytes`, depth first, as far as the sizes are sane.
pub fn boxes(bytes: &[u8]) -> Vec<BoxSpan> {
    let mut out = Vec::new();
    walk(bytes, 0..bytes.len(), &mut Vec::new(), &mut out);
    out
}

fn walk(bytes: &[u8], range: Range<usize>, parents: &mut Vec<usize>, out: &mut Vec<BoxSpan>) {
    let mut at = range.start;
    while at + 8 <= range.end {
        let size = u32::from_be_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]) as usize;
        if size < 8 || at + size > range.end {
            return;
        }
        let kind = [bytes[at + 4], bytes[at + 5], bytes[at + 6], bytes[at + 7]];
        out.push(BoxSpan {
            kind,
            range: at..at + size,
            parents: parents.clone(),
        });
        if CONTAINERS.contains(&&kind) {
            parents.push(at);
            walk(bytes, at + 8..at + size, parents, out);
            parents.pop();
        }
        at += size;
    }
}

/// The first box of type `kind`.
pub fn find(bytes: &[u8], kind: &[u8; 4]) -> Option<BoxSpan> {
    boxes(bytes).into_iter().find(|b| &b.kind == kind)
}

/// `bytes` with the payload of `span` replaced by `payload`, the sizes of the box and of the
/// boxes holding it adjusted. `None` when a size would not fit in 32 bits.
pub fn with_payload(bytes: &[u8], span: &BoxSpan, payload: &[u8]) -> Option<Vec<u8>> {
    let old = span.range.len() as i64;
    let new = 8 + payload.len() as i64;
    let mut out = bytes.to_vec();
    for &start in span.parents.iter().chain([&span.range.start]) {
        let size = u32::from_be_bytes(out[start..start + 4].try_into().ok()?) as i64;
        let size = u32::try_from(size - old + new).ok()?;
        out[start..start + 4].copy_from_slice(&size.to_be_bytes());
    }
    out.splice(span.range.start + 8..span.range.end, payload.iter().copied());
    Some(out)
}

/// A full box's payload: version 0, no flags, then `body`.
fn full_box(body: &[u8]) -> Vec<u8> {
    [&[0u8; 4][..], body].concat()
}

/// An `stts` payload of `(sample_count, sample_delta)` entries.
pub fn stts_payload(entries: &[(u32, u32)]) -> Vec<u8> {
    let mut body = (entries.len() as u32).to_be_bytes().to_vec();
    for (count, delta) in entries {
        body.extend_from_slice(&count.to_be_bytes());
        body.extend_from_slice(&delta.to_be_bytes());
    }
    full_box(&body)
}

/// `valid` (an MP4 with one track) with its `stts` box replaced by one of `entries`.
pub fn with_stts(valid: &[u8], entries: &[(u32, u32)]) -> Option<Vec<u8>> {
    with_payload(valid, &find(valid, b"stts")?, &stts_payload(entries))
}

/// The first hostile file of issue #23: `valid` with an `stts` box of no entries (no sample has
/// a time; `mp4` 0.14 panicked reading the first sample).
pub fn empty_stts(valid: &[u8]) -> Option<Vec<u8>> {
    with_stts(valid, &[])
}

/// The second: `valid` with an `stts` box whose sample counts overflow 32 bits when summed, and a
/// delta at the limit.
pub fn overflowing_stts(valid: &[u8]) -> Option<Vec<u8>> {
    with_stts(valid, &[(1, u32::MAX), (u32::MAX, u32::MAX)])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bx(kind: &[u8; 4], payload: &[u8]) -> Vec<u8> {
        [&((8 + payload.len()) as u32).to_be_bytes()[..], kind, payload].concat()
    }

    #[test]
    fn a_payload_edit_resizes_the_boxes_around_it() {
        let stts = bx(b"stts", &stts_payload(&[(3, 10)]));
        let file = [bx(b"ftyp", b"isom"), bx(b"moov", &bx(b"stbl", &stts))].concat();
        let span = find(&file, b"stts").unwrap();
        assert_eq!(span.parents.len(), 2);
        let edited = empty_stts(&file).unwrap();
        assert_eq!(edited.len(), file.len() - 8);
        let again = find(&edited, b"stts").unwrap();
        assert_eq!(&edited[again.range.clone()], &bx(b"stts", &stts_payload(&[]))[..]);
        let moov = find(&edited, b"moov").unwrap();
        assert_eq!(moov.range.end, edited.len(), "moov still spans to the end");
    }
}
