//! A cache directory's inventory tells current from stale, orphaned and partial entries of both
//! kinds, `clean` removes exactly the waste, and a rebuild removes the cache it supersedes.

// The data crate's tiny datasets.
#[path = "../../vidloc-data/tests/common/mod.rs"]
mod common;

use std::path::{Path, PathBuf};

use vidloc_cache::inventory::{CacheInventory, EntryKind, EntryState};
use vidloc_cache::{CacheStatus, FrameStore};
use vidloc_data::image::{InputMode, StoreSpec};
use vidloc_data::{Dataset, Split};

const SPEC: StoreSpec = StoreSpec {
    width: 8,
    height: 6,
    mode: InputMode::Rgb,
};

fn files_with(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, to.join(p.file_name().unwrap())).unwrap();
    }
}

fn repaint_first_test_frame(root: &Path) {
    common::repaint_color(root, 2, 0, 7);
}

fn states(inventory: &CacheInventory) -> Vec<(EntryState, EntryKind)> {
    inventory.entries.iter().map(|e| (e.state, e.kind)).collect()
}

#[test]
fn a_rebuild_removes_the_cache_it_supersedes() {
    let (tmp, root) = common::small_scene();
    let cache = tmp.path().join("cache");
    let ds = Dataset::open(&root).unwrap();
    FrameStore::open_or_build(&ds, Split::Train, &SPEC, &cache).unwrap();
    FrameStore::open_or_build(&ds, Split::Test, &SPEC, &cache).unwrap();
    let before = files_with(&cache, "frames");
    assert_eq!(before.len(), 2);
    repaint_first_test_frame(&root);
    let ds = Dataset::open(&root).unwrap();
    let (_, status) = FrameStore::open_or_build(&ds, Split::Test, &SPEC, &cache).unwrap();
    assert_eq!(status, CacheStatus::Built);
    let after = files_with(&cache, "frames");
    assert_eq!(after.len(), 2, "{after:?}");
    assert_eq!(files_with(&cache, "json").len(), 2);
    // The training split's cache is untouched; the test split's is the new one.
    assert_eq!(before.iter().filter(|f| after.contains(f)).count(), 1);
    let inventory = CacheInventory::scan(&cache, &ds).unwrap();
    assert_eq!(
        states(&inventory),
        vec![(EntryState::Current, EntryKind::Frames); 2]
    );
}

#[test]
fn the_inventory_judges_every_entry_and_clean_removes_the_waste() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let built = tmp.path().join("built");
    FrameStore::open_or_build(&ds, Split::Train, &SPEC, &built).unwrap();
    FrameStore::open_or_build(&ds, Split::Test, &SPEC, &built).unwrap();
    // Judged after the test split's files changed: its cache is stale, the training one current.
    let cache = tmp.path().join("cache");
    copy_dir(&built, &cache);
    repaint_first_test_frame(&root);
    let ds = Dataset::open(&root).unwrap();

    // Features made from the current training frames (the header names them at key.frames).
    let train_header = files_with(&cache, "json")
        .into_iter()
        .find(|p| p.to_string_lossy().contains("-train-"))
        .unwrap();
    let frames_key: serde_json::Value =
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&train_header).unwrap()).unwrap()
            ["key"]
            .clone();
    let features = serde_json::json!({"key": {"version": 2, "frames": frames_key}, "dim": 4, "frames": 2});
    std::fs::write(cache.join("features-0123.json"), features.to_string()).unwrap();
    std::fs::write(cache.join("features-0123.f32"), [0u8; 32]).unwrap();
    // Features of a dataset that is gone.
    let mut gone = features.clone();
    gone["key"]["frames"]["dataset_root"] = serde_json::json!(tmp.path().join("no-such-dataset"));
    std::fs::write(cache.join("features-gone.json"), gone.to_string()).unwrap();
    std::fs::write(cache.join("features-gone.f32"), [0u8; 16]).unwrap();
    // A data file without its header, a killed writer's temporary, and a JSON file of no cache.
    std::fs::write(cache.join("room-train-rgb-8x6-ffff.frames"), [0u8; 10]).unwrap();
    std::fs::write(cache.join(".tmp-abc123"), [0u8; 5]).unwrap();
    std::fs::write(cache.join("notes.json"), "{\"hello\": 1}").unwrap();

    let inventory = CacheInventory::scan(&cache, &ds).unwrap();
    let mut got = states(&inventory);
    got.sort();
    let mut want = vec![
        (EntryState::Current, EntryKind::Frames),
        (EntryState::Current, EntryKind::Features),
        (EntryState::Stale, EntryKind::Frames),
        (EntryState::Orphaned, EntryKind::Features),
        (EntryState::Orphaned, EntryKind::Frames),
        (EntryState::Partial, EntryKind::Temporary),
    ];
    want.sort();
    assert_eq!(got, want);
    let stale = inventory
        .entries
        .iter()
        .find(|e| e.state == EntryState::Stale)
        .unwrap();
    assert_eq!(stale.frames.as_ref().unwrap().split, Split::Test);
    let report = inventory.render();
    assert!(report.contains("stale") && report.contains("--clean"), "{report}");

    let waste = inventory.bytes(Some(EntryState::Stale))
        + inventory.bytes(Some(EntryState::Orphaned))
        + inventory.bytes(Some(EntryState::Partial));
    let cleaned = inventory.clean(false).unwrap();
    assert_eq!((cleaned.entries, cleaned.bytes), (4, waste));
    let left = CacheInventory::scan(&cache, &ds).unwrap();
    assert!(
        left.entries.iter().all(|e| e.state == EntryState::Current),
        "{:?}",
        states(&left)
    );
    assert_eq!(left.entries.len(), 2);
    assert!(
        cache.join("notes.json").is_file(),
        "a file of no cache is not the inventory's"
    );
    assert_eq!(left.clean(true).unwrap().entries, 2);
    assert!(CacheInventory::scan(&cache, &ds).unwrap().entries.is_empty());
}

#[test]
fn an_absent_directory_holds_nothing() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let inventory = CacheInventory::scan(&tmp.path().join("none"), &ds).unwrap();
    assert!(inventory.entries.is_empty());
    assert_eq!(inventory.bytes(None), 0);
}
