//! What a cache directory holds, and its cleanup (`vidloc dataset cache`).
//!
//! A cache directory (`<dataset>/.vidloc-cache` by default, [`default_cache_dir`]; `--cache DIR`
//! may share one between datasets) holds entries of two kinds, each a data file and a JSON header
//! written after it: decoded frames (`<stem>.frames`, [`crate`]) and backbone features
//! (`features-<hash>.f32`, written by `vidloc_nn`'s frozen-backbone training). Both headers name
//! the decoded frames they were made from by a [`CacheKey`] — the frames' header at `key`, the
//! features' at `key.frames` — so one reader tells, for either kind, which dataset split and
//! resolution an entry belongs to and whether the dataset's files are still the ones it was built
//! from.
//!
//! An entry is
//! * **current** when its key is the one the dataset's files give now (a run would read it);
//! * **stale** when it belongs to the dataset but its files have changed since (edited, added or
//!   removed frames): its key can never match again;
//! * **orphaned** when its dataset is gone, its header is unreadable or its data file is missing;
//! * **partial** for a temporary file a killed writer left (`.tmp-*`);
//! * **other** when it belongs to another dataset that still exists (kept: a shared directory).
//!
//! A rebuild of a split's frames removes the entries it supersedes ([`remove_superseded`]), so a
//! directory holds at most one frame cache per split, resolution and input mode of a dataset, and
//! the features made from it. [`CacheInventory::clean`] removes the stale, orphaned and partial
//! entries (or every entry).

use std::collections::hash_map::Entry;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use crate::key::{CacheKey, canonical_root};
use vidloc_data::image::StoreSpec;
use vidloc_data::{DataError, Dataset, Split};

/// Where a dataset's caches live unless the user names a directory.
pub fn default_cache_dir(dataset: &Dataset) -> PathBuf {
    dataset.root.join(".vidloc-cache")
}

/// What an entry caches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EntryKind {
    /// Decoded frames of a split.
    Frames,
    /// Backbone features of a split's decoded frames.
    Features,
    /// A temporary file of an interrupted writer.
    Temporary,
}

/// Whether an entry is of use (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EntryState {
    Current,
    Stale,
    Orphaned,
    Partial,
    Other,
}

impl EntryState {
    /// Whether [`CacheInventory::clean`] removes such entries without `all`.
    pub fn is_waste(self) -> bool {
        matches!(
            self,
            EntryState::Stale | EntryState::Orphaned | EntryState::Partial
        )
    }

    fn name(self) -> &'static str {
        match self {
            EntryState::Current => "current",
            EntryState::Stale => "stale",
            EntryState::Orphaned => "orphaned",
            EntryState::Partial => "partial",
            EntryState::Other => "other dataset",
        }
    }
}

/// One cache entry: its files and what its header says.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CacheEntry {
    pub kind: EntryKind,
    pub state: EntryState,
    /// The entry's files (data and header), as found.
    pub files: Vec<PathBuf>,
    /// Bytes on disk, all files together.
    pub bytes: u64,
    /// The decoded frames the entry was made from (absent for an unreadable header).
    pub frames: Option<CacheKey>,
}

/// The entries of one cache directory, judged against one dataset.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CacheInventory {
    pub dir: PathBuf,
    pub entries: Vec<CacheEntry>,
}

/// What [`CacheInventory::clean`] removed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Cleaned {
    pub entries: usize,
    pub bytes: u64,
}

impl std::fmt::Display for Cleaned {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "removed {} entries, {}", self.entries, megabytes(self.bytes))
    }
}

/// The files of one stem in a directory listing.
#[derive(Default)]
struct Stem {
    header: Option<PathBuf>,
    data: Option<PathBuf>,
}

/// Data file extensions of the two kinds.
const FRAMES_EXT: &str = "frames";
const FEATURES_EXT: &str = "f32";

/// The key of the decoded frames a header names (`key` or `key.frames`), or `None` when the header
/// is not a cache header.
fn header_frames_key(text: &str) -> Option<(EntryKind, CacheKey)> {
    let header: serde_json::Value = serde_json::from_str(text).ok()?;
    let key = header.get("key")?;
    if let Some(frames) = key.get("frames").filter(|f| f.is_object()) {
        return Some((EntryKind::Features, serde_json::from_value(frames.clone()).ok()?));
    }
    Some((EntryKind::Frames, serde_json::from_value(key.clone()).ok()?))
}

fn file_bytes(path: &Path) -> u64 {
    std::fs::metadata(path).map(|m| m.len()).unwrap_or(0)
}

fn same_place(a: &CacheKey, b: &CacheKey) -> bool {
    a.dataset_root == b.dataset_root && a.split == b.split && a.store == b.store
}

/// The keys `dataset`'s files give now, one per (split, stored size) asked for: computed once each.
struct CurrentKeys<'a> {
    dataset: &'a Dataset,
    root: PathBuf,
    keys: HashMap<(Split, StoreSpec), CacheKey>,
}

impl<'a> CurrentKeys<'a> {
    fn new(dataset: &'a Dataset) -> CurrentKeys<'a> {
        CurrentKeys {
            dataset,
            root: canonical_root(dataset),
            keys: HashMap::new(),
        }
    }

    fn state_of(&mut self, key: &CacheKey) -> Result<EntryState, DataError> {
        if key.dataset_root != self.root {
            return Ok(if key.dataset_root.is_dir() {
                EntryState::Other
            } else {
                EntryState::Orphaned
            });
        }
        let current = self.current(key.split, &key.store)?;
        Ok(if current == key {
            EntryState::Current
        } else {
            EntryState::Stale
        })
    }

    fn current(&mut self, split: Split, store: &StoreSpec) -> Result<&CacheKey, DataError> {
        Ok(match self.keys.entry((split, *store)) {
            Entry::Occupied(known) => known.into_mut(),
            Entry::Vacant(slot) => slot.insert(CacheKey::new(self.dataset, split, store)?),
        })
    }
}

impl CacheInventory {
    /// Lists `dir` (an absent directory holds nothing) and judges every entry against
    /// `dataset` as its files are now.
    pub fn scan(dir: &Path, dataset: &Dataset) -> Result<CacheInventory, DataError> {
        let mut stems: BTreeMap<String, Stem> = BTreeMap::new();
        let mut entries = Vec::new();
        let listing = match std::fs::read_dir(dir) {
            Ok(listing) => listing,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(CacheInventory {
                    dir: dir.to_path_buf(),
                    entries,
                });
            }
            Err(e) => return Err(DataError::io(dir, e)),
        };
        for item in listing {
            let path = item.map_err(|e| DataError::io(dir, e))?.path();
            let Some(name) = path.file_name().and_then(|n| n.to_str()) else {
                continue;
            };
            if name.starts_with(".tmp-") {
                entries.push(CacheEntry {
                    kind: EntryKind::Temporary,
                    state: EntryState::Partial,
                    bytes: file_bytes(&path),
                    files: vec![path],
                    frames: None,
                });
                continue;
            }
            let Some((stem, ext)) = name.rsplit_once('.') else {
                continue;
            };
            let slot = stems.entry(stem.to_string()).or_default();
            match ext {
                "json" => slot.header = Some(path),
                FRAMES_EXT | FEATURES_EXT => slot.data = Some(path),
                _ => {}
            }
        }
        let mut current = CurrentKeys::new(dataset);
        for (stem, files) in stems {
            let judged = files
                .header
                .as_ref()
                .and_then(|h| std::fs::read_to_string(h).ok())
                .and_then(|text| header_frames_key(&text));
            let kind = match (&judged, &files.data) {
                (Some((kind, _)), _) => *kind,
                (None, Some(d)) if d.extension().is_some_and(|e| e == FEATURES_EXT) => EntryKind::Features,
                (None, Some(_)) => EntryKind::Frames,
                // A JSON file of no cache (not a header, no data file): not ours to judge.
                (None, None) => continue,
            };
            let state = match (&judged, &files.data) {
                (Some((_, key)), Some(_)) => current.state_of(key)?,
                _ => EntryState::Orphaned,
            };
            let files: Vec<PathBuf> = files.data.into_iter().chain(files.header).collect();
            debug_assert!(!files.is_empty(), "stem {stem} has a file");
            entries.push(CacheEntry {
                kind,
                state,
                bytes: files.iter().map(|f| file_bytes(f)).sum(),
                files,
                frames: judged.map(|(_, key)| key),
            });
        }
        entries.sort_by(|a, b| (a.state, a.kind, &a.files).cmp(&(b.state, b.kind, &b.files)));
        Ok(CacheInventory {
            dir: dir.to_path_buf(),
            entries,
        })
    }

    /// Bytes held by the entries in `state` (all entries: `None`).
    pub fn bytes(&self, state: Option<EntryState>) -> u64 {
        self.entries
            .iter()
            .filter(|e| state.is_none_or(|s| e.state == s))
            .map(|e| e.bytes)
            .sum()
    }

    /// Removes the stale, orphaned and partial entries, or every entry with `all`.
    pub fn clean(&self, all: bool) -> Result<Cleaned, DataError> {
        let mut cleaned = Cleaned::default();
        for entry in self.entries.iter().filter(|e| all || e.state.is_waste()) {
            for file in &entry.files {
                match std::fs::remove_file(file) {
                    Ok(()) => {}
                    Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                    Err(e) => return Err(DataError::io(file, e)),
                }
            }
            cleaned.entries += 1;
            cleaned.bytes += entry.bytes;
        }
        Ok(cleaned)
    }

    /// One line per entry (state, kind, split, resolution, frames, size) and the totals.
    pub fn render(&self) -> String {
        let mut s = format!(
            "cache {}: {} entries, {}\n",
            self.dir.display(),
            self.entries.len(),
            megabytes(self.bytes(None))
        );
        for e in &self.entries {
            let what = match &e.frames {
                Some(k) => format!(
                    "{} {} {}x{} ({} frames)",
                    k.split, k.store.mode, k.store.width, k.store.height, k.frame_count
                ),
                None => "-".to_string(),
            };
            let name = e.files[0]
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let kind = match e.kind {
                EntryKind::Frames => "frames",
                EntryKind::Features => "features",
                EntryKind::Temporary => "temporary",
            };
            s += &format!(
                "  {:<13} {:<9} {:<32} {:>10}  {name}\n",
                e.state.name(),
                kind,
                what,
                megabytes(e.bytes)
            );
        }
        let waste: u64 = self
            .entries
            .iter()
            .filter(|e| e.state.is_waste())
            .map(|e| e.bytes)
            .sum();
        if waste > 0 {
            s += &format!(
                "{} in stale, orphaned or partial entries: `--clean` removes them\n",
                megabytes(waste)
            );
        }
        s
    }
}

fn megabytes(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

/// After the frames of `key` were written to `dir`: removes the entries of the same dataset, split,
/// resolution and input mode built from other files (an earlier state of the dataset; their keys
/// can never match again), frames and the features made from them. Entries that cannot be read
/// are left for [`CacheInventory::clean`]; a file that cannot be removed is an error.
pub fn remove_superseded(dir: &Path, key: &CacheKey) -> Result<Cleaned, DataError> {
    let mut cleaned = Cleaned::default();
    let listing = std::fs::read_dir(dir).map_err(|e| DataError::io(dir, e))?;
    for item in listing {
        let header = item.map_err(|e| DataError::io(dir, e))?.path();
        if header.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let Some((kind, old)) = std::fs::read_to_string(&header)
            .ok()
            .and_then(|text| header_frames_key(&text))
        else {
            continue;
        };
        if !same_place(&old, key) || old == *key {
            continue;
        }
        let data = header.with_extension(match kind {
            EntryKind::Features => FEATURES_EXT,
            _ => FRAMES_EXT,
        });
        for file in [&data, &header] {
            let bytes = file_bytes(file);
            match std::fs::remove_file(file) {
                Ok(()) => cleaned.bytes += bytes,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(DataError::io(file, e)),
            }
        }
        cleaned.entries += 1;
    }
    Ok(cleaned)
}
