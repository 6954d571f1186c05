//! The model file round-trips exactly, and every kind of damage is a clear error naming the file.

mod common;

use std::path::Path;

use vidloc_forest::model_io::{self, MAGIC, VERSION};
use vidloc_forest::{Forest, ForestConfig, ForestError, TreeConfig};

fn small_forest() -> Forest {
    let frames = common::training_frames(6, 5);
    let config = ForestConfig {
        trees: 2,
        frames_per_tree: 4,
        pixels_per_frame: 300,
        tree: TreeConfig {
            max_depth: 8,
            features_per_node: 16,
            ..TreeConfig::default()
        },
        seed: 3,
        ..ForestConfig::default()
    };
    Forest::train(frames.as_slice(), common::camera(), &config).unwrap()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn save_then_load_gives_the_same_forest_and_leaves_no_temporary_file() {
    let forest = small_forest();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.forest");
    model_io::save(&forest, &path).unwrap();
    let back = model_io::load(&path).unwrap();
    assert_eq!(back, forest);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("room.forest")]);
    // Overwriting an existing model works too.
    model_io::save(&forest, &path).unwrap();
    assert_eq!(model_io::load(&path).unwrap(), forest);
}

#[test]
fn truncated_file_is_a_clear_error_at_every_length() {
    let bytes = model_io::to_bytes(&small_forest());
    let dir = tempfile::tempdir().unwrap();
    for len in [0, 5, 8, 11, 12, 40, 80, bytes.len() / 2, bytes.len() - 1] {
        let path = write(dir.path(), "cut.forest", &bytes[..len]);
        let err = model_io::load(&path).unwrap_err();
        let msg = err.to_string();
        match (len < MAGIC.len(), &err) {
            (true, ForestError::BadMagic { .. }) | (false, ForestError::Truncated { .. }) => {}
            _ => panic!("length {len}: unexpected error {err:?}"),
        }
        assert!(msg.contains(&*path.to_string_lossy()), "{msg}");
        if len >= MAGIC.len() {
            assert!(msg.contains("truncated"), "{msg}");
        }
    }
}

#[test]
fn wrong_magic_and_wrong_version_are_refused_by_name() {
    let mut bytes = model_io::to_bytes(&small_forest());
    let dir = tempfile::tempdir().unwrap();
    bytes[0] = b'X';
    let path = write(dir.path(), "magic.forest", &bytes);
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(
        msg.contains("magic.forest") && msg.contains("wrong magic"),
        "{msg}"
    );

    let mut bytes = model_io::to_bytes(&small_forest());
    bytes[8..12].copy_from_slice(&(VERSION + 1).to_le_bytes());
    let path = write(dir.path(), "version.forest", &bytes);
    let err = model_io::load(&path).unwrap_err();
    assert!(
        matches!(err, ForestError::UnsupportedVersion { found, .. } if found == VERSION + 1),
        "{err:?}"
    );
    assert!(err.to_string().contains("version.forest"), "{err}");

    let missing = dir.path().join("missing.forest");
    let msg = model_io::load(&missing).unwrap_err().to_string();
    assert!(msg.contains("missing.forest"), "{msg}");
}

#[test]
fn trailing_bytes_and_bad_structure_are_corrupt() {
    let forest = small_forest();
    let dir = tempfile::tempdir().unwrap();
    let mut bytes = model_io::to_bytes(&forest);
    bytes.push(0);
    let path = write(dir.path(), "trailing.forest", &bytes);
    assert!(matches!(model_io::load(&path), Err(ForestError::Corrupt { .. })));

    // The first node of the first tree is the root split: point its left child back at itself.
    // Header: 8 magic + 4 version + 32 camera + 16 info + 8 seed + 8 time + 4 tree count + 4 nodes.
    let mut bytes = model_io::to_bytes(&forest);
    let root = 8 + 4 + 32 + 16 + 8 + 8 + 4 + 4;
    assert!(bytes[root] == 1 || bytes[root] == 2, "root is a split");
    let left = root + 3 + 5 * 4;
    bytes[left..left + 4].copy_from_slice(&0u32.to_le_bytes());
    let path = write(dir.path(), "cycle.forest", &bytes);
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(msg.contains("cycle.forest") && msg.contains("corrupt"), "{msg}");

    let mut bytes = model_io::to_bytes(&forest);
    bytes[root] = 9;
    let path = write(dir.path(), "tag.forest", &bytes);
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(msg.contains("unknown node tag 9"), "{msg}");
}
