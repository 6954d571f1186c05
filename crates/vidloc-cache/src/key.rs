//! What identifies a decoded-frame cache: the [`CacheKey`] (dataset root, split, stored size and
//! mode, the colour lens, and a hash of the frame files' paths, sizes and modification times),
//! and the file stem derived from it.

use std::path::{Path, PathBuf};
use std::time::UNIX_EPOCH;

use vidloc_data::image::StoreSpec;
use vidloc_data::lens::CameraLens;
use vidloc_data::{DataError, Dataset, Split};

/// Bumped whenever the file format or the key changes (2: the content digest in the header; 3:
/// frame files hashed by their name under the dataset root).
const FORMAT_VERSION: u32 = 3;
/// What identifies a cache.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CacheKey {
    pub version: u32,
    /// Canonical dataset root.
    pub dataset_root: PathBuf,
    pub split: Split,
    pub store: StoreSpec,
    pub frame_count: usize,
    /// FNV-1a hash (hex) of every frame's image names under the root, sizes and modification times.
    pub frames_hash: String,
    /// The colour camera the frames were undistorted for; absent for a pinhole camera (so the
    /// key, and the file name, of a pinhole dataset's cache are what they were before lenses).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_lens: Option<CameraLens>,
}

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.write(&v.to_le_bytes());
    }
}

/// 64-bit FNV-1a of `bytes`, 16 hex digits: the content hash the caches are keyed by.
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h = Fnv::new();
    h.write(bytes);
    format!("{:016x}", h.0)
}

/// Hashes a frame file's name (relative to the dataset root, so that the key does not depend on
/// how the root was spelled: `data/room`, `./data/room` or an absolute path), size and
/// modification time.
fn hash_file(h: &mut Fnv, root: &Path, path: &Path) -> Result<(), DataError> {
    let meta = std::fs::metadata(path).map_err(|e| DataError::io(path, e))?;
    let mtime = meta
        .modified()
        .ok()
        .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
        .map_or(0, |d| d.as_nanos());
    h.write(
        path.strip_prefix(root)
            .unwrap_or(path)
            .as_os_str()
            .as_encoded_bytes(),
    );
    h.write_u64(meta.len());
    h.write(&mtime.to_le_bytes());
    Ok(())
}

impl CacheKey {
    /// The key of a split of `dataset` at `store`, from the files as they are now.
    pub fn new(dataset: &Dataset, split: Split, store: &StoreSpec) -> Result<CacheKey, DataError> {
        let mut h = Fnv::new();
        let mut count = 0;
        for f in dataset.frames(split) {
            if store.mode.uses_color() {
                hash_file(&mut h, &dataset.root, &f.color)?;
            }
            if let Some(d) = f.depth.as_ref().filter(|_| store.mode.uses_depth()) {
                hash_file(&mut h, &dataset.root, d)?;
            }
            h.write(f.sequence.as_bytes());
            h.write_u64(f.index as u64);
            count += 1;
        }
        h.write_u64(dataset.depth_units_per_metre().to_bits());
        Ok(CacheKey {
            version: FORMAT_VERSION,
            dataset_root: canonical_root(dataset),
            split,
            store: *store,
            frame_count: count,
            frames_hash: format!("{:016x}", h.0),
            color_lens: dataset.color_lens(),
        })
    }

    /// File stem of the cache in its directory.
    pub(super) fn stem(&self, scene: &str) -> String {
        let mut h = Fnv::new();
        h.write(serde_json::to_string(self).unwrap_or_default().as_bytes());
        let s = &self.store;
        format!(
            "{scene}-{}-{}-{}x{}-{:016x}",
            self.split, s.mode, s.width, s.height, h.0
        )
    }
}

/// The dataset's root as keys name it: canonical (links and `..` resolved), as given if that fails.
pub(crate) fn canonical_root(dataset: &Dataset) -> PathBuf {
    dataset
        .root
        .canonicalize()
        .unwrap_or_else(|_| dataset.root.clone())
}
