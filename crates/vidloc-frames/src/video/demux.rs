//! The H.264 track of an MP4 file as a list of validated samples, read without the `mp4` crate's
//! sample reader.
//!
//! Why not `mp4::Mp4Reader::read_sample`: it trusts the sample tables and unwraps (an empty or
//! overflowing `stts` box panics at `track.rs:553`; fragmented files underflow and overflow in
//! several places). Here the crate only parses the boxes, from a reader that goes backwards only
//! a few times ([`super::seek_budget`]: no endless loop on a box of size 0) and behind [`super::guard`] (a panic
//! in the parser becomes an error, as a last resort); every sample's file offset, size, presentation time and sync
//! flag is then resolved from the raw tables with checked arithmetic before any sample is read:
//! `stsz` non-empty and its bytes no more than the file holds, `stts` (and `ctts`, when present)
//! covering exactly the `stsz` samples, `stsc` starting at chunk 1 with increasing chunks of at
//! least one sample, `stco`/`co64` holding the chunks those samples need, and every sample inside
//! the file. Fragmented MP4 (`moof` boxes) is refused with the `ffmpeg` command that rewrites it.
//! A sample is then one seek and one read of its (already bounded) bytes.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use mp4::{MediaType, Mp4Track, TrackType};

use super::seek_budget::SeekBudget;
use super::{ffmpeg_hint, guard};
use vidloc_data::DataError;

/// Where one sample lies and when it is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sample {
    offset: u64,
    size: u32,
    /// Presentation time in the track's time scale (decode time + composition offset).
    pts: i64,
    sync: bool,
}

/// The H.264 track of an MP4 file, its sample tables checked against the file.
pub struct H264Track {
    path: PathBuf,
    file: BufReader<File>,
    /// Ticks per second of the sample times.
    timescale: u32,
    /// Bytes of each NAL unit's length prefix in a sample.
    length_size: usize,
    /// The SPS and PPS in Annex B form, put in front of every sync sample.
    parameter_sets: Vec<u8>,
    samples: Vec<Sample>,
}

/// What [`H264Track::open`] takes from the parsed boxes before the reader is dropped.
struct Header {
    timescale: u32,
    length_size: usize,
    parameter_sets: Vec<u8>,
    samples: Vec<Sample>,
}

impl H264Track {
    /// Parses the container of `path` and checks the H.264 track's sample tables; reads no
    /// sample.
    pub fn open(path: &Path) -> Result<H264Track, DataError> {
        let file = File::open(path).map_err(|e| DataError::io(path, e))?;
        let size = file.metadata().map_err(|e| DataError::io(path, e))?.len();
        let parse_from = file.try_clone().map_err(|e| DataError::io(path, e))?;
        let header = guard::no_panic(path, "the MP4 box parser", || {
            parse(path, SeekBudget::new(parse_from), size)
        })??;
        Ok(H264Track {
            path: path.to_path_buf(),
            file: BufReader::new(file),
            timescale: header.timescale,
            length_size: header.length_size,
            parameter_sets: header.parameter_sets,
            samples: header.samples,
        })
    }

    /// The number of samples (coded pictures).
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the track has no samples (never true of an opened track).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Every sample's presentation time in seconds, in presentation order: the `k`-th decoded
    /// picture's time.
    pub fn presentation_times(&self) -> Vec<f64> {
        let mut pts: Vec<i64> = self.samples.iter().map(|s| s.pts).collect();
        pts.sort_unstable();
        let scale = f64::from(self.timescale);
        pts.into_iter().map(|t| t as f64 / scale).collect()
    }

    /// Sample `index` (from 0, decode order) in Annex B form (start codes), with the SPS and PPS
    /// in front when it is a sync sample or the first one.
    pub fn annex_b(&mut self, index: usize) -> Result<Vec<u8>, DataError> {
        let sample = *self.samples.get(index).ok_or_else(|| {
            DataError::file(
                &self.path,
                format!("no sample {} (the track has {})", index + 1, self.len()),
            )
        })?;
        let fail = |e: std::io::Error| {
            DataError::file(&self.path, format!("sample {}: cannot read it: {e}", index + 1))
        };
        let mut bytes = vec![0; sample.size as usize];
        self.file.seek(SeekFrom::Start(sample.offset)).map_err(fail)?;
        self.file.read_exact(&mut bytes).map_err(fail)?;
        let mut out = if sample.sync || index == 0 {
            self.parameter_sets.clone()
        } else {
            Vec::with_capacity(bytes.len() + 16)
        };
        to_annex_b(&bytes, self.length_size, &mut out)
            .map_err(|e| DataError::file(&self.path, format!("sample {}: {e}", index + 1)))?;
        Ok(out)
    }
}

/// The H.264 track's header and validated samples, from the boxes of a file of `size` bytes.
fn parse(path: &Path, reader: SeekBudget, size: u64) -> Result<Header, DataError> {
    let bad = |what: String| DataError::file(path, format!("{what}; {}", ffmpeg_hint(path)));
    let reader = mp4::Mp4Reader::read_header(reader, size)
        .map_err(|e| bad(format!("not a readable MP4 file ({e})")))?;
    let mut others: Vec<String> = Vec::new();
    let mut h264 = None;
    let mut ids: Vec<&u32> = reader.tracks().keys().collect();
    ids.sort();
    for id in ids {
        let track = &reader.tracks()[id];
        if !matches!(track.track_type(), Ok(TrackType::Video)) {
            continue;
        }
        match track.media_type() {
            Ok(MediaType::H264) if h264.is_none() => h264 = Some(track),
            Ok(MediaType::H264) => {}
            Ok(MediaType::H265) => others.push("H.265/HEVC".into()),
            Ok(MediaType::VP9) => others.push("VP9".into()),
            Ok(other) => others.push(other.to_string()),
            Err(_) => others.push(track.box_type().map_or("unknown".into(), |b| b.to_string())),
        }
    }
    let Some(track) = h264 else {
        return Err(bad(if others.is_empty() {
            "no video track".to_string()
        } else {
            format!("video in {} (vidloc decodes H.264 only)", others.join(", "))
        }));
    };
    if reader.is_fragmented() || !track.trafs.is_empty() {
        return Err(DataError::file(
            path,
            format!(
                "a fragmented MP4 (moof boxes), which vidloc does not read; rewrite it with \
                 `ffmpeg -i {} -c copy -movflags +faststart whole.mp4`",
                path.display()
            ),
        ));
    }
    let stbl = &track.trak.mdia.minf.stbl;
    let avcc = &stbl
        .stsd
        .avc1
        .as_ref()
        .ok_or_else(|| bad("an H.264 track without its avc1 sample entry".into()))?
        .avcc;
    if avcc.sequence_parameter_sets.is_empty() || avcc.picture_parameter_sets.is_empty() {
        return Err(bad("the H.264 track has no SPS or no PPS in its avcC box".into()));
    }
    let mut parameter_sets = Vec::new();
    for nal in avcc
        .sequence_parameter_sets
        .iter()
        .chain(&avcc.picture_parameter_sets)
    {
        parameter_sets.extend_from_slice(&[0, 0, 0, 1]);
        parameter_sets.extend_from_slice(&nal.bytes);
    }
    let timescale = track.timescale();
    if timescale == 0 {
        return Err(bad("the H.264 track's time scale (mdhd) is 0".into()));
    }
    let samples = sample_table(track, size).map_err(|e| bad(format!("bad sample table: {e}")))?;
    Ok(Header {
        timescale,
        length_size: usize::from(avcc.length_size_minus_one) + 1,
        parameter_sets,
        samples,
    })
}

/// Every sample of the track's `stbl` box, checked against a file of `file_size` bytes (see the module
/// documentation); the error names the box and the problem.
fn sample_table(track: &Mp4Track, file_size: u64) -> Result<Vec<Sample>, String> {
    let stbl = &track.trak.mdia.minf.stbl;
    let stsz = &stbl.stsz;
    let n = stsz.sample_count;
    if n == 0 {
        return Err("stsz lists no samples".into());
    }
    let size_of = |i: u32| -> u32 {
        if stsz.sample_size > 0 {
            stsz.sample_size
        } else {
            stsz.sample_sizes[i as usize]
        }
    };
    if stsz.sample_size == 0 && stsz.sample_sizes.len() != n as usize {
        return Err(format!(
            "stsz declares {n} samples but holds {} sizes",
            stsz.sample_sizes.len()
        ));
    }
    // Samples do not overlap, so together they fit in the file: this also bounds `n` (and the
    // table allocated below) by the file size for a constant sample size.
    let fits = (0..n)
        .try_fold(0u64, |sum, i| {
            let sum = sum + u64::from(size_of(i));
            (sum <= file_size).then_some(sum)
        })
        .is_some();
    if !fits {
        return Err(format!(
            "stsz: the {n} samples hold more bytes than the file's {file_size}"
        ));
    }

    let pts = presentation_times(track, n)?;
    let offsets = sample_offsets(track, n, &size_of, file_size)?;
    let sync: Option<std::collections::HashSet<u32>> = stbl
        .stss
        .as_ref()
        .map(|stss| stss.entries.iter().copied().collect());
    Ok((0..n)
        .map(|i| Sample {
            offset: offsets[i as usize],
            size: size_of(i),
            pts: pts[i as usize],
            sync: sync.as_ref().is_none_or(|s| s.contains(&(i + 1))),
        })
        .collect())
}

/// Each sample's presentation time: decode times from `stts`, plus `ctts` offsets when present.
fn presentation_times(track: &Mp4Track, n: u32) -> Result<Vec<i64>, String> {
    let stbl = &track.trak.mdia.minf.stbl;
    let stts = &stbl.stts.entries;
    if stts.is_empty() {
        return Err("stts has no entries (no sample times)".into());
    }
    let covered: u64 = stts.iter().map(|e| u64::from(e.sample_count)).sum();
    if covered != u64::from(n) {
        return Err(format!("stts gives times for {covered} samples, stsz has {n}"));
    }
    let mut pts = Vec::with_capacity(n as usize);
    let mut time: i64 = 0;
    for entry in stts {
        for _ in 0..entry.sample_count {
            pts.push(time);
            time = time
                .checked_add(i64::from(entry.sample_delta))
                .ok_or("stts: the sample times overflow")?;
        }
    }
    if let Some(ctts) = &stbl.ctts {
        let covered: u64 = ctts.entries.iter().map(|e| u64::from(e.sample_count)).sum();
        if covered != u64::from(n) {
            return Err(format!("ctts gives offsets for {covered} samples, stsz has {n}"));
        }
        let mut i = 0;
        for entry in &ctts.entries {
            for _ in 0..entry.sample_count {
                pts[i] = pts[i]
                    .checked_add(i64::from(entry.sample_offset))
                    .ok_or("ctts: a presentation time overflows")?;
                i += 1;
            }
        }
    }
    Ok(pts)
}

/// Each sample's byte offset, from the chunks of `stsc` and their offsets in `stco`/`co64`;
/// every sample must lie inside the file.
fn sample_offsets(
    track: &Mp4Track,
    n: u32,
    size_of: &dyn Fn(u32) -> u32,
    file_size: u64,
) -> Result<Vec<u64>, String> {
    let stbl = &track.trak.mdia.minf.stbl;
    let chunk_offsets: Vec<u64> = match (&stbl.stco, &stbl.co64) {
        (Some(stco), _) => stco.entries.iter().map(|&o| u64::from(o)).collect(),
        (None, Some(co64)) => co64.entries.clone(),
        (None, None) => return Err("neither stco nor co64 (no chunk offsets)".into()),
    };
    let stsc = &stbl.stsc.entries;
    match stsc.first() {
        None => return Err("stsc has no entries".into()),
        Some(e) if e.first_chunk != 1 => {
            return Err(format!("stsc starts at chunk {}, not 1", e.first_chunk));
        }
        Some(_) => {}
    }
    let mut offsets = Vec::with_capacity(n as usize);
    for (k, entry) in stsc.iter().enumerate() {
        if entry.samples_per_chunk == 0 {
            return Err(format!("stsc entry {} has chunks of 0 samples", k + 1));
        }
        // This entry's chunks run up to the next entry's first chunk (the last: to the end).
        let end = match stsc.get(k + 1) {
            Some(next) if next.first_chunk <= entry.first_chunk => {
                return Err(format!(
                    "stsc entry {} starts at chunk {}, not after chunk {}",
                    k + 2,
                    next.first_chunk,
                    entry.first_chunk
                ));
            }
            Some(next) => u64::from(next.first_chunk),
            None => chunk_offsets.len() as u64 + 1,
        };
        for chunk in u64::from(entry.first_chunk)..end {
            if offsets.len() == n as usize {
                break;
            }
            let Some(&start) = chunk_offsets.get((chunk - 1) as usize) else {
                return Err(format!(
                    "stsc needs chunk {chunk}, the chunk offset table has {}",
                    chunk_offsets.len()
                ));
            };
            let mut at = start;
            for _ in 0..entry.samples_per_chunk {
                if offsets.len() == n as usize {
                    break;
                }
                let i = offsets.len() as u32;
                let end = at
                    .checked_add(u64::from(size_of(i)))
                    .filter(|&e| e <= file_size)
                    .ok_or_else(|| {
                        format!(
                            "sample {} ({} bytes at offset {at}) lies outside the file's {file_size} bytes",
                            i + 1,
                            size_of(i)
                        )
                    })?;
                offsets.push(at);
                at = end;
            }
        }
    }
    if offsets.len() < n as usize {
        return Err(format!(
            "the chunks of stsc/stco hold {} of the {n} samples",
            offsets.len()
        ));
    }
    Ok(offsets)
}

/// Why an MP4 sample is not a sequence of length-prefixed NAL units.
#[derive(Debug, thiserror::Error)]
enum BadSample {
    #[error("truncated NAL unit length")]
    TruncatedLength,
    #[error("NAL unit of {0} bytes overruns the sample")]
    Overrun(usize),
}

/// Appends the NAL units of an MP4 sample (each prefixed by its `length_size`-byte length) to
/// `out` in Annex B form (each prefixed by a start code).
fn to_annex_b(mut sample: &[u8], length_size: usize, out: &mut Vec<u8>) -> Result<(), BadSample> {
    while !sample.is_empty() {
        if sample.len() < length_size {
            return Err(BadSample::TruncatedLength);
        }
        let len = sample[..length_size]
            .iter()
            .fold(0usize, |n, &b| n << 8 | b as usize);
        sample = &sample[length_size..];
        if len > sample.len() {
            return Err(BadSample::Overrun(len));
        }
        out.extend_from_slice(&[0, 0, 0, 1]);
        out.extend_from_slice(&sample[..len]);
        sample = &sample[len..];
    }
    Ok(())
}
