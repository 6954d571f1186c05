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
//! Frames of a distorted lens are stored undistorted ([`crate::lens`]); the lens is part of the
//! key, so a cache written before the distortion was read or changed is never reused.
//!
//! Both are written atomically, the `.json` last, so a cache is either complete or absent. A
//! cache whose key does not match the dataset as it is now (files edited, frames added) is
//! rebuilt, and the entries it supersedes are removed ([`inventory::remove_superseded`]: a
//! directory holds one cache per split, resolution and mode of a dataset). The header holds the XXH3-128 digest of the `.frames` file ([`crate::integrity`]):
//! a damaged cache (a flipped byte, a truncation, an unreadable header) is rebuilt too, and
//! [`CacheStatus::Rebuilt`] says why, for the caller's warning. [`FrameStore`] is the in-memory
//! form, read in one `read` call. [`inventory`] lists and cleans a cache directory.

use std::ops::Range;
use std::path::Path;
use std::time::Instant;

use rand::RngCore;
use rayon::prelude::*;

use crate::atomic::{write_atomic, write_bytes_atomic};
use crate::image::{DepthImage, RgbImage, StoreSpec, StoredFrame, View, frame_rng};
use crate::integrity::{Digest, check_content};
use crate::text::read_to_string;
use crate::{DataError, Dataset, Frame, Split};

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

/// The decoded frames of one split at one resolution and input mode, in memory.
#[derive(Debug, Clone)]
pub struct FrameStore {
    spec: StoreSpec,
    frame_bytes: usize,
    bytes: Vec<u8>,
    sequences: Vec<(String, Range<usize>)>,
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
        let frames: Vec<&Frame> = dataset.frames(split).collect();
        let fb = frame_bytes(spec);
        let units = dataset.depth_units_per_metre();
        let lens = dataset.color_lens();
        let mut bytes = Vec::with_capacity(frames.len() * fb);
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
            for e in encoded {
                bytes.extend_from_slice(&e);
            }
        }
        Ok(FrameStore {
            spec: *spec,
            frame_bytes: fb,
            bytes,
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
        let store = FrameStore::decode(dataset, split, spec)?;
        write_atomic(&data_path, |w| w.write_all(&store.bytes))?;
        let header = Header {
            key,
            frame_bytes: store.frame_bytes,
            content: Digest::of(&store.bytes),
        };
        let json =
            serde_json::to_string_pretty(&header).map_err(|e| DataError::file(&json_path, e.to_string()))?;
        write_bytes_atomic(&json_path, json.as_bytes())?;
        inventory::remove_superseded(cache_dir, &header.key)?;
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
        let bytes = std::fs::read(data_path).map_err(|e| DataError::io(data_path, e))?;
        if let Err(damage) = check_content(
            &bytes,
            header.frame_bytes * key.frame_count,
            header.content,
            data_path,
        ) {
            return Ok(Lookup::Damaged(damage.to_string()));
        }
        Ok(Lookup::Found(FrameStore {
            spec: key.store,
            frame_bytes: header.frame_bytes,
            bytes,
            sequences: sequence_ranges(dataset, split),
        }))
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.bytes.len().checked_div(self.frame_bytes).unwrap_or(0)
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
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

    /// Bytes in memory.
    pub fn size_bytes(&self) -> usize {
        self.bytes.len()
    }

    fn frame(&self, i: usize) -> &[u8] {
        &self.bytes[i * self.frame_bytes..(i + 1) * self.frame_bytes]
    }

    /// Frame `i` as images (8-bit colour, depth in metres). Panics if `i ≥ len()`.
    pub fn stored(&self, i: usize) -> StoredFrame {
        let (w, h) = (self.spec.width, self.spec.height);
        let plane = w as usize * h as usize;
        let mut bytes = self.frame(i);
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
        StoredFrame { rgb, depth }
    }

    /// Frame `i`'s `C×H×W` tensor under `view` (augmentation drawn from `rng`).
    pub fn tensor(&self, i: usize, view: &View, rng: &mut dyn RngCore) -> Vec<f32> {
        view.tensor(&self.stored(i), self.spec.mode, rng)
    }

    /// A clip's `T×C×H×W` tensor: one crop position and one jitter draw for the whole clip.
    pub fn clip_tensor(&self, indices: &[usize], view: &View, rng: &mut dyn RngCore) -> Vec<f32> {
        let draw = view.draw(self.spec.width, self.spec.height, rng);
        let mut out = Vec::new();
        for &i in indices {
            out.extend(view.tensor_drawn(&self.stored(i), self.spec.mode, &draw));
        }
        out
    }
}

/// Loader throughput measured by [`bench_load`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadBench {
    pub frames: usize,
    /// First pass: decode every image, build and write the cache, make every tensor.
    pub first_pass_fps: f64,
    /// Cached pass: read the cache file and make every tensor.
    pub cached_pass_fps: f64,
    /// In-memory epoch: make every tensor from the store already loaded (no I/O).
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
    let epoch = |store: &FrameStore| {
        let checksum: f64 = (0..store.len())
            .into_par_iter()
            .map(|i| {
                let mut rng = frame_rng(seed, i as u64);
                store
                    .tensor(i, view, &mut rng)
                    .iter()
                    .map(|&v| v as f64)
                    .sum::<f64>()
            })
            .sum();
        std::hint::black_box(checksum);
    };
    let pass = || -> Result<(f64, CacheStatus, FrameStore), DataError> {
        let t = Instant::now();
        let (store, status) = FrameStore::open_or_build(dataset, split, spec, cache_dir)?;
        epoch(&store);
        Ok((store.len() as f64 / t.elapsed().as_secs_f64(), status, store))
    };
    let (first, status, _) = pass()?;
    let (cached, _, store) = pass()?;
    let t = Instant::now();
    epoch(&store);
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
