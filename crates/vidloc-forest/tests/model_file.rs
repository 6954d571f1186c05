//! The model file round-trips exactly, and every kind of damage is a clear error naming the file.

mod common;

use std::path::Path;

use vidloc_data::integrity::{SEAL_BYTES, seal};
use vidloc_forest::MotionPrior;
use vidloc_forest::model_io::{self, VERSION, VERSION_NO_MOTION, VERSION_UNSEALED};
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

/// `bytes` (a sealed model, edited) sealed again, so the edit reaches the structural checks.
fn resealed(bytes: &[u8]) -> Vec<u8> {
    let mut content = bytes[..bytes.len() - SEAL_BYTES].to_vec();
    seal(&mut content);
    content
}

/// Offset of the motion prior's flag: 8 magic + 4 version + 32 camera + 8 image size + 16 info
/// + 8 seed + 8 time.
const MOTION: usize = 8 + 4 + 32 + 8 + 16 + 8 + 8;

/// Header bytes before the first tree's first node of a model without a motion prior: the flag
/// byte, 4 tree count, 4 nodes.
const ROOT: usize = MOTION + 1 + 4 + 4;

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
        match (len, &err) {
            (0..8, ForestError::BadMagic { .. }) | (8..12, ForestError::Truncated { .. }) => {}
            (12.., _) if msg.contains("checksum mismatch") => {}
            _ => panic!("length {len}: unexpected error {err:?}"),
        }
        assert!(msg.contains(&*path.to_string_lossy()), "{msg}");
    }
    // A truncation that also carries a valid checksum is caught by the structural checks.
    let cut = resealed(&bytes[..bytes.len() - 40]);
    let path = write(dir.path(), "cut.forest", &cut);
    let err = model_io::load(&path).unwrap_err();
    assert!(matches!(err, ForestError::Truncated { .. }), "{err:?}");
}

#[test]
fn a_byte_flip_anywhere_is_a_checksum_error_naming_the_file() {
    let bytes = model_io::to_bytes(&small_forest());
    let dir = tempfile::tempdir().unwrap();
    let mut flips = 0;
    for at in (0..bytes.len()).step_by(1024).chain([bytes.len() - 1]) {
        let mut damaged = bytes.clone();
        damaged[at] ^= 0x10;
        let path = write(dir.path(), "flip.forest", &damaged);
        let msg = model_io::load(&path).unwrap_err().to_string();
        assert!(msg.contains("flip.forest"), "{msg}");
        // The magic and the version are checked before the checksum (other one-line errors).
        if at >= 12 {
            assert!(msg.contains("checksum mismatch"), "byte {at}: {msg}");
        }
        flips += 1;
    }
    assert!(flips >= 3, "{} bytes", bytes.len());
}

#[test]
fn the_training_image_size_is_recorded_and_other_frame_sizes_are_refused() {
    let forest = small_forest();
    let (w, h) = forest.info.image_size.expect("recorded");
    let frames = common::training_frames(1, 5);
    let image = &frames[0].image;
    assert_eq!((w as usize, h as usize), (image.width(), image.height()));
    let back = model_io::from_bytes(&model_io::to_bytes(&forest), Path::new("m")).unwrap();
    assert_eq!(back.info.image_size, Some((w, h)));
    assert!(forest.check_frame_size(w as usize, h as usize).is_ok());
    let msg = forest
        .check_frame_size(2 * w as usize, h as usize)
        .unwrap_err()
        .to_string();
    assert!(msg.contains(&format!("{w}×{h}")), "{msg}");
}

#[test]
fn a_version_1_model_without_checksum_or_image_size_still_loads() {
    let forest = small_forest();
    let bytes = model_io::to_bytes(&forest);
    let mut v1 = bytes[..bytes.len() - SEAL_BYTES].to_vec();
    assert_eq!(
        v1[MOTION], 0,
        "a forest trained without walks has no motion prior"
    );
    v1.remove(MOTION);
    v1.drain(44..52);
    v1[8..12].copy_from_slice(&VERSION_UNSEALED.to_le_bytes());
    let dir = tempfile::tempdir().unwrap();
    let back = model_io::load(&write(dir.path(), "old.forest", &v1)).unwrap();
    assert_eq!(back.info.image_size, None);
    assert_eq!(back.trees, forest.trees);
}

#[test]
fn the_motion_prior_round_trips_and_a_version_2_model_loads_without_one() {
    let mut forest = small_forest();
    forest.info.motion = Some(MotionPrior {
        translation_m: 0.063,
        rotation_deg: 9.85,
    });
    let bytes = model_io::to_bytes(&forest);
    let back = model_io::from_bytes(&bytes, Path::new("m")).unwrap();
    assert_eq!(back, forest);
    // Version 2: the same bytes without the flag and the two numbers.
    let mut v2 = bytes[..bytes.len() - SEAL_BYTES].to_vec();
    assert_eq!(v2[MOTION], 1);
    v2.drain(MOTION..MOTION + 17);
    v2[8..12].copy_from_slice(&VERSION_NO_MOTION.to_le_bytes());
    seal(&mut v2);
    let back = model_io::from_bytes(&v2, Path::new("m")).unwrap();
    assert_eq!(back.info.motion, None);
    assert_eq!(back.trees, forest.trees);
    // A prior that is not a positive number is damage, named.
    let mut bad = bytes[..bytes.len() - SEAL_BYTES].to_vec();
    bad[MOTION + 1..MOTION + 9].copy_from_slice(&(-1.0f64).to_le_bytes());
    seal(&mut bad);
    let msg = model_io::from_bytes(&bad, Path::new("bad.forest"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("bad.forest") && msg.contains("motion prior"),
        "{msg}"
    );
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
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(msg.contains("checksum mismatch"), "{msg}");
    // Bytes after the last tree under a valid checksum: corrupt.
    let mut content = model_io::to_bytes(&forest);
    content.truncate(content.len() - SEAL_BYTES);
    content.push(0);
    seal(&mut content);
    let path = write(dir.path(), "trailing.forest", &content);
    assert!(matches!(model_io::load(&path), Err(ForestError::Corrupt { .. })));

    // The first node of the first tree is the root split: point its left child back at itself.
    let mut bytes = model_io::to_bytes(&forest);
    assert!(bytes[ROOT] == 1 || bytes[ROOT] == 2, "root is a split");
    let left = ROOT + 3 + 5 * 4;
    bytes[left..left + 4].copy_from_slice(&0u32.to_le_bytes());
    let path = write(dir.path(), "cycle.forest", &resealed(&bytes));
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(msg.contains("cycle.forest") && msg.contains("corrupt"), "{msg}");

    let mut bytes = model_io::to_bytes(&forest);
    bytes[ROOT] = 9;
    let path = write(dir.path(), "tag.forest", &resealed(&bytes));
    let msg = model_io::load(&path).unwrap_err().to_string();
    assert!(msg.contains("unknown node tag 9"), "{msg}");
}
