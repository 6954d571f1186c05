//! Decoded-frame cache: decode every frame of a split once, at the stored resolution, and read
//! the pixels back on later epochs without decoding anything.
//!
//! On disk a cache is two files in the cache directory, named after a hash of its key:
//!
//! * `<scene>-<split>-<mode>-<W>x<H>-<hash>.frames`: per frame, in split order, `W·H·3` bytes
//!   of RGB (row-major, interleaved) if the mode has colour, then `W·H` little-endian `u16` of
//!   depth in millimetres (0 = no reading) if it has depth;
//! * the same name with `.json`: the [`CacheKey`] (dataset root, split, resolution, mode, the
//!   colour lens when it is distorted, and a hash of the frame list with each file's size and
//!   modification time) and the frame size.
//!
//! Frames of a distorted lens are stored undistorted ([`vidloc_data::lens`]); the lens is part of the
//! key, so a cache written before the distortion was read or changed is never reused.
//!
//! Both are written atomically, the `.json` last, so a cache is either complete or absent. A
//! cache whose key does not match the dataset as it is now (files edited, frames added) is
//! rebuilt, and the entries it supersedes are removed ([`inventory::remove_superseded`]: a
//! directory holds one cache per split, resolution and mode of a dataset). The header holds the
//! XXH3-128 digest of the `.frames` file ([`vidloc_data::integrity`]): a damaged cache (a flipped
//! byte, a truncation, an unreadable header) is rebuilt too, and [`CacheStatus::Rebuilt`] says
//! why, for the caller's warning.
//!
//! [`FrameStore`] reads a cached split frame by frame from its file (positioned reads, from any
//! thread), so a process holds none of it: the kernel's page cache keeps what fits in memory (a
//! split of 100 000 frames is 1.5 GB at 64×48 RGB-D, 44 GB at 7-Scenes' 341×256). [`inventory`]
//! lists and cleans a cache directory.

#![cfg_attr(not(test), deny(clippy::unwrap_used))]

use std::borrow::Cow;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::RngCore;
use rayon::prelude::*;

use vidloc_data::atomic::{write_atomic, write_bytes_atomic};
use vidloc_data::image::{DepthImage, RgbImage, StoreSpec, StoredFrame, View, frame_rng};
use vidloc_data::integrity::{Digest, content_mismatch};
use vidloc_data::text::read_to_string;
use vidloc_data::{DataError, Dataset, Frame, Split};

pub mod inventory;
mod key;

pub use inventory::default_cache_dir;
pub use key::{CacheKey, content_hash};

/// Frames decoded per parallel batch while building (bounds memory held beyond the store).
const BATCH: usize = 256;

#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct Header {
    key: CacheKey,
    frame_bytes: usize,
    /// Digest of the `.frames` file.
    content: Digest,
}

/// Whether [`FrameStore::open_or_build`] decoded the frames or read an existing cache.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CacheStatus {
    Built,
    Loaded,
    /// A cache of the same key was there but damaged (the reason, naming the file): it was
    /// rebuilt. Callers print the reason as a warning.
    Rebuilt(String),
}

impl CacheStatus {
    /// The status of a build after the lookup found `damaged` (a reason) or nothing.
    pub fn after_lookup(damaged: Option<String>) -> CacheStatus {
        damaged.map_or(CacheStatus::Built, CacheStatus::Rebuilt)
    }
}

/// What a cache lookup found on disk.
pub enum Lookup<T> {
    /// A valid cache for the key.
    Found(T),
    /// No cache for this key (absent, or written for other files or another format).
    Absent,
    /// A cache for this key whose content is damaged: why, naming the file.
    Damaged(String),
}

/// The decoded frames of one split at one resolution and input mode.
#[derive(Debug)]
pub struct FrameStore {
    spec: StoreSpec,
    frame_bytes: usize,
    count: usize,
    frames: Frames,
    sequences: Vec<(String, Range<usize>)>,
}

/// Where a store's frames are.
#[derive(Debug)]
enum Frames {
    /// In memory: a split decoded without a cache ([`FrameStore::decode`]).
    Memory(Vec<u8>),
    /// In the cache file (checked against its digest when opened), read frame by frame. The
    /// file is never changed in place: a rebuild replaces it by a rename, which an open store
    /// does not see (it keeps reading the file it opened).
    File { file: std::fs::File, path: PathBuf },
}

/// Fills `buf` from `file` at byte `offset` without moving a shared cursor (threads read at once).
#[cfg(unix)]
fn read_exact_at(file: &std::fs::File, buf: &mut [u8], offset: u64) -> std::io::Result<()> {
    std::os::unix::fs::FileExt::read_exact_at(file, buf, offset)
}

#[cfg(windows)]
fn read_exact_at(file: &std::fs::File, mut buf: &mut [u8], mut offset: u64) -> std::io::Result<()> {
    while !buf.is_empty() {
        match std::os::windows::fs::FileExt::seek_read(file, buf, offset)? {
            0 => return Err(std::io::ErrorKind::UnexpectedEof.into()),
            n => {
                buf = &mut buf[n..];
                offset += n as u64;
            }
        }
    }
    Ok(())
}

fn frame_bytes(spec: &StoreSpec) -> usize {
    let plane = spec.width as usize * spec.height as usize;
    let color = if spec.mode.uses_color() { 3 * plane } else { 0 };
    let depth = if spec.mode.uses_depth() { 2 * plane } else { 0 };
    color + depth
}

/// Encodes one stored frame into its cache bytes.
fn encode(stored: &StoredFrame, out: &mut Vec<u8>) {
    if let Some(c) = &stored.rgb {
        out.extend_from_slice(&c.data);
    }
    if let Some(d) = &stored.depth {
        for &m in &d.data {
            let mm = if m > 0.0 {
                (m as f64 * 1000.0).round().clamp(1.0, 65534.0) as u16
            } else {
                0
            };
            out.extend_from_slice(&mm.to_le_bytes());
        }
    }
}

fn sequence_ranges(dataset: &Dataset, split: Split) -> Vec<(String, Range<usize>)> {
    let mut start = 0;
    dataset
        .sequences(split)
        .map(|s| {
            let r = start..start + s.frames.len();
            start = r.end;
            (s.name.clone(), r)
        })
        .collect()
}

impl FrameStore {
    /// Decodes every frame of a split (in parallel) into memory, without touching disk.
    pub fn decode(dataset: &Dataset, split: Split, spec: &StoreSpec) -> Result<FrameStore, DataError> {
        let mut bytes = Vec::with_capacity(dataset.frame_count(split) * frame_bytes(spec));
        let count = decode_batches(dataset, split, spec, |batch| {
            bytes.extend_from_slice(batch);
            Ok(())
        })?;
        Ok(FrameStore {
            spec: *spec,
            frame_bytes: frame_bytes(spec),
            count,
            frames: Frames::Memory(bytes),
            sequences: sequence_ranges(dataset, split),
        })
    }

    /// A store reading the `count` frames of `path`.
    fn open_file(
        path: &Path,
        spec: &StoreSpec,
        count: usize,
        dataset: &Dataset,
        split: Split,
    ) -> Result<FrameStore, DataError> {
        let file = std::fs::File::open(path).map_err(|e| DataError::io(path, e))?;
        Ok(FrameStore {
            spec: *spec,
            frame_bytes: frame_bytes(spec),
            count,
            frames: Frames::File {
                file,
                path: path.to_path_buf(),
            },
            sequences: sequence_ranges(dataset, split),
        })
    }

    /// Reads the cache of this split at `spec` from `cache_dir` if it exists and matches the
    /// dataset as it is now; otherwise decodes the split and writes the cache.
    pub fn open_or_build(
        dataset: &Dataset,
        split: Split,
        spec: &StoreSpec,
        cache_dir: &Path,
    ) -> Result<(FrameStore, CacheStatus), DataError> {
        let key = CacheKey::new(dataset, split, spec)?;
        let stem = key.stem(&dataset.name);
        let data_path = cache_dir.join(format!("{stem}.frames"));
        let json_path = cache_dir.join(format!("{stem}.json"));
        let damaged = match FrameStore::read_cache(&key, &data_path, &json_path, dataset, split)? {
            Lookup::Found(store) => return Ok((store, CacheStatus::Loaded)),
            Lookup::Absent => None,
            Lookup::Damaged(reason) => Some(reason),
        };
        std::fs::create_dir_all(cache_dir).map_err(|e| DataError::io(cache_dir, e))?;
        // Decoded batch by batch into the file: never the whole split in memory.
        // The writer speaks io::Error: a decoding error is kept aside and returned in its place.
        let mut digest = Digest::builder();
        let mut failure = None;
        let mut count = 0;
        write_atomic(&data_path, |w| {
            let written = decode_batches(dataset, split, spec, |batch| {
                digest.update(batch);
                w.write_all(batch).map_err(|e| DataError::io(&data_path, e))
            });
            match written {
                Ok(n) => count = n,
                Err(e) => failure = Some(e),
            }
            failure
                .as_ref()
                .map_or(Ok(()), |_| Err(std::io::Error::other("decoding failed")))
        })
        .map_err(|e| failure.take().unwrap_or(e))?;
        let header = Header {
            key,
            frame_bytes: frame_bytes(spec),
            content: digest.finish(),
        };
        let json =
            serde_json::to_string_pretty(&header).map_err(|e| DataError::file(&json_path, e.to_string()))?;
        write_bytes_atomic(&json_path, json.as_bytes())?;
        inventory::remove_superseded(cache_dir, &header.key)?;
        let store = FrameStore::open_file(&data_path, spec, count, dataset, split)?;
        Ok((store, CacheStatus::after_lookup(damaged)))
    }

    /// The cache if present and valid for `key` (see [`Lookup`]).
    fn read_cache(
        key: &CacheKey,
        data_path: &Path,
        json_path: &Path,
        dataset: &Dataset,
        split: Split,
    ) -> Result<Lookup<FrameStore>, DataError> {
        if !json_path.is_file() || !data_path.is_file() {
            return Ok(Lookup::Absent);
        }
        let header: Header = match serde_json::from_str(&read_to_string(json_path)?) {
            Ok(h) => h,
            Err(e) => {
                return Ok(Lookup::Damaged(format!(
                    "{}: unreadable cache header ({e})",
                    json_path.display()
                )));
            }
        };
        if header.key != *key || header.frame_bytes != frame_bytes(&key.store) {
            return Ok(Lookup::Absent);
        }
        // The whole file is read once, for its digest, and then frame by frame as asked.
        let (digest, len) = Digest::of_file(data_path)?;
        let written = (header.frame_bytes * key.frame_count) as u64;
        if len != written || digest != header.content {
            let damage = content_mismatch(data_path, len, written, header.content);
            return Ok(Lookup::Damaged(damage.to_string()));
        }
        Ok(Lookup::Found(FrameStore::open_file(
            data_path,
            &key.store,
            key.frame_count,
            dataset,
            split,
        )?))
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Resolution and mode of the stored frames.
    pub fn spec(&self) -> &StoreSpec {
        &self.spec
    }

    /// Frame ranges of each sequence of the split, in split order (frame `i` of the store is
    /// frame `i − range.start` of that sequence).
    pub fn sequence_ranges(&self) -> &[(String, Range<usize>)] {
        &self.sequences
    }

    /// Bytes of the stored frames (in memory or in the cache file).
    pub fn size_bytes(&self) -> usize {
        self.count * self.frame_bytes
    }

    /// Frame `i`'s bytes. Panics if `i ≥ len()`.
    fn frame(&self, i: usize) -> Result<Cow<'_, [u8]>, DataError> {
        assert!(i < self.count, "frame {i} of a store of {} frames", self.count);
        let fb = self.frame_bytes;
        match &self.frames {
            Frames::Memory(bytes) => Ok(Cow::Borrowed(&bytes[i * fb..(i + 1) * fb])),
            Frames::File { file, path } => {
                let mut buf = vec![0; fb];
                read_exact_at(file, &mut buf, (i * fb) as u64).map_err(|e| DataError::io(path, e))?;
                Ok(Cow::Owned(buf))
            }
        }
    }

    /// Frame `i` as images (8-bit colour, depth in metres). Panics if `i ≥ len()`; an error when
    /// the cache file cannot be read.
    pub fn stored(&self, i: usize) -> Result<StoredFrame, DataError> {
        let (w, h) = (self.spec.width, self.spec.height);
        let plane = w as usize * h as usize;
        let frame = self.frame(i)?;
        let mut bytes: &[u8] = &frame;
        let rgb = self.spec.mode.uses_color().then(|| {
            let (c, rest) = bytes.split_at(3 * plane);
            bytes = rest;
            RgbImage {
                width: w,
                height: h,
                data: c.to_vec(),
            }
        });
        let depth = self.spec.mode.uses_depth().then(|| DepthImage {
            width: w,
            height: h,
            data: bytes
                .chunks_exact(2)
                .map(|b| u16::from_le_bytes([b[0], b[1]]) as f32 / 1000.0)
                .collect(),
        });
        Ok(StoredFrame { rgb, depth })
    }

    /// Frame `i`'s `C×H×W` tensor under `view` (augmentation drawn from `rng`).
    pub fn tensor(&self, i: usize, view: &View, rng: &mut dyn RngCore) -> Result<Vec<f32>, DataError> {
        Ok(view.tensor(&self.stored(i)?, self.spec.mode, rng))
    }

    /// A clip's `T×C×H×W` tensor: one crop position and one jitter draw for the whole clip.
    pub fn clip_tensor(
        &self,
        indices: &[usize],
        view: &View,
        rng: &mut dyn RngCore,
    ) -> Result<Vec<f32>, DataError> {
        let draw = view.draw(self.spec.width, self.spec.height, rng);
        let mut out = Vec::new();
        for &i in indices {
            out.extend(view.tensor_drawn(&self.stored(i)?, self.spec.mode, &draw));
        }
        Ok(out)
    }
}

/// Decodes the frames of a split in parallel batches of [`BATCH`], handing each batch's bytes
/// (frames in split order) to `sink`; the number of frames.
fn decode_batches(
    dataset: &Dataset,
    split: Split,
    spec: &StoreSpec,
    mut sink: impl FnMut(&[u8]) -> Result<(), DataError>,
) -> Result<usize, DataError> {
    let frames: Vec<&Frame> = dataset.frames(split).collect();
    let fb = frame_bytes(spec);
    let units = dataset.depth_units_per_metre();
    let lens = dataset.color_lens();
    let mut batch_bytes = Vec::with_capacity(BATCH.min(frames.len()) * fb);
    for batch in frames.chunks(BATCH) {
        let encoded: Vec<Vec<u8>> = batch
            .par_iter()
            .map(|f| {
                let stored = spec.decode_frame_undistorted(f, units, lens.as_ref())?;
                let mut out = Vec::with_capacity(fb);
                encode(&stored, &mut out);
                Ok(out)
            })
            .collect::<Result<_, DataError>>()?;
        batch_bytes.clear();
        for e in &encoded {
            batch_bytes.extend_from_slice(e);
        }
        sink(&batch_bytes)?;
    }
    Ok(frames.len())
}

/// Loader throughput measured by [`bench_load`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadBench {
    pub frames: usize,
    /// First pass: decode every image, build and write the cache, make every tensor.
    pub first_pass_fps: f64,
    /// Cached pass: read the cache file and make every tensor.
    pub cached_pass_fps: f64,
    /// Epoch from the open store: every tensor made from the stored frames (the cache file, by
    /// now in the page cache), nothing decoded or checked.
    pub in_memory_fps: f64,
    /// Whether the first pass found an existing cache (then it was not a decoding pass).
    pub first_pass_was_cached: bool,
    pub cache_bytes: usize,
}

/// Measures frames per second of a decoding pass, a cached pass (cache file read included) and an
/// in-memory epoch over one split. Tensors are
/// made with `view` and augmentation streams from `seed`.
pub fn bench_load(
    dataset: &Dataset,
    split: Split,
    spec: &StoreSpec,
    view: &View,
    cache_dir: &Path,
    seed: u64,
) -> Result<LoadBench, DataError> {
    let epoch = |store: &FrameStore| -> Result<(), DataError> {
        let sums: Vec<f64> = (0..store.len())
            .into_par_iter()
            .map(|i| {
                let mut rng = frame_rng(seed, i as u64);
                let t = store.tensor(i, view, &mut rng)?;
                Ok(t.iter().map(|&v| v as f64).sum::<f64>())
            })
            .collect::<Result<_, DataError>>()?;
        std::hint::black_box(sums.iter().sum::<f64>());
        Ok(())
    };
    let pass = || -> Result<(f64, CacheStatus, FrameStore), DataError> {
        let t = Instant::now();
        let (store, status) = FrameStore::open_or_build(dataset, split, spec, cache_dir)?;
        epoch(&store)?;
        Ok((store.len() as f64 / t.elapsed().as_secs_f64(), status, store))
    };
    let (first, status, _) = pass()?;
    let (cached, _, store) = pass()?;
    let t = Instant::now();
    epoch(&store)?;
    let in_memory = store.len() as f64 / t.elapsed().as_secs_f64();
    Ok(LoadBench {
        frames: store.len(),
        first_pass_fps: first,
        cached_pass_fps: cached,
        in_memory_fps: in_memory,
        first_pass_was_cached: status == CacheStatus::Loaded,
        cache_bytes: store.size_bytes(),
    })
}
