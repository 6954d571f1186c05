//! The decoded-frame cache gives the same tensors as decoding, reads back without decoding, and
//! is rebuilt when the dataset changes.

// The data crate's tiny datasets.
#[path = "../../vidloc-data/tests/common/mod.rs"]
mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vidloc_cache::{CacheStatus, FrameStore, bench_load};
use vidloc_data::image::{InputMode, Preprocess, StoreSpec, View, load_frames_chw};
use vidloc_data::{Dataset, Split};

/// Frames stored at `width × height` in `mode`.
fn stored_at(width: u32, height: u32, mode: InputMode) -> StoreSpec {
    StoreSpec { width, height, mode }
}

#[test]
fn cached_tensors_equal_decoded_tensors() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let spec = stored_at(6, 4, InputMode::Rgbd);
    let view = View::eval(4, 4);
    let cache_dir = tmp.path().join("cache");
    let (built, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!((status, built.len()), (CacheStatus::Built, 3));
    let (loaded, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Loaded);
    assert_eq!(built.sequence_ranges(), &[("seq-01".to_string(), 0..3)]);
    let frames: Vec<_> = ds.frames(Split::Train).collect();
    let direct = load_frames_chw(&Preprocess { store: spec, view }, &frames, 1000.0, 0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for (i, d) in direct.iter().enumerate() {
        let t = loaded.tensor(i, &view, &mut rng).unwrap();
        assert_eq!(t.len(), 4 * 4 * 4);
        // Depth is cached in whole millimetres.
        assert!(t.iter().zip(d).all(|(a, b)| (a - b).abs() < 1e-3), "frame {i}");
        assert_eq!(built.stored(i).unwrap(), loaded.stored(i).unwrap());
    }
    // A clip tensor is the frames' tensors one after another under one draw.
    let clip = loaded.clip_tensor(&[2, 0], &view, &mut rng).unwrap();
    assert_eq!(clip.len(), 2 * 64);
    assert_eq!(&clip[..64], loaded.tensor(2, &view, &mut rng).unwrap().as_slice());
}

#[test]
fn changed_images_invalidate_the_cache() {
    let (tmp, root) = common::small_scene();
    let spec = stored_at(8, 6, InputMode::Rgb);
    let cache_dir = tmp.path().join("cache");
    let ds = Dataset::open(&root).unwrap();
    FrameStore::open_or_build(&ds, Split::Test, &spec, &cache_dir).unwrap();
    common::repaint_color(&root, 2, 0, 7);
    let (store, status) = FrameStore::open_or_build(&ds, Split::Test, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Built);
    assert!(store.stored(0).unwrap().rgb.unwrap().data.iter().all(|&v| v == 7));
    // Another resolution or mode is another cache.
    let other = stored_at(4, 3, InputMode::Rgb);
    assert_eq!(
        FrameStore::open_or_build(&ds, Split::Test, &other, &cache_dir)
            .unwrap()
            .1,
        CacheStatus::Built
    );
    // Nothing but complete cache files in the directory.
    for e in std::fs::read_dir(&cache_dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(name.ends_with(".frames") || name.ends_with(".json"), "{name}");
    }
}

#[test]
fn a_truncated_cache_is_rebuilt() {
    let (tmp, root) = common::small_scene();
    let spec = stored_at(8, 6, InputMode::Depth);
    let cache_dir = tmp.path().join("cache");
    let ds = Dataset::open(&root).unwrap();
    FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    let data = common::file_with_ext(&cache_dir, "frames");
    std::fs::write(&data, b"short").unwrap();
    let (store, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert!(matches!(status, CacheStatus::Rebuilt(_)), "{status:?}");
    // Depth ramp of frame 1 (pixel p: 0.5 + 0.01 p + 0.1 m, pixel 0 invalid) survives in mm.
    let d = store.stored(1).unwrap().depth.unwrap();
    assert_eq!(d.data[0], 0.0);
    assert!((d.data[10] - 0.7).abs() < 1e-6);
}

#[test]
fn bench_reports_both_passes() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let spec = stored_at(8, 6, InputMode::Rgb);
    let b = bench_load(
        &ds,
        Split::Train,
        &spec,
        &View::train(6, 6),
        &tmp.path().join("c"),
        1,
    )
    .unwrap();
    assert_eq!(b.frames, 3);
    assert!(!b.first_pass_was_cached);
    assert!(b.first_pass_fps > 0.0 && b.cached_pass_fps > 0.0 && b.in_memory_fps > 0.0);
    assert_eq!(b.cache_bytes, 3 * 8 * 6 * 3);
}

#[test]
fn a_damaged_cache_is_rebuilt_with_the_reason_and_never_read() {
    let (tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    let spec = stored_at(6, 4, InputMode::Rgbd);
    let cache_dir = tmp.path().join("cache");
    FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    // The frames as decoded, in memory (a store reads its cache file, which this test damages).
    let built = FrameStore::decode(&ds, Split::Train, &spec).unwrap();
    let file_with = |ext: &str| common::file_with_ext(&cache_dir, ext);
    let frames = file_with("frames");
    let original = std::fs::read(&frames).unwrap();
    let damages: Vec<Vec<u8>> = vec![
        {
            let mut b = original.clone();
            b[original.len() / 3] ^= 0x01;
            b
        },
        [original.as_slice(), &[0u8; 100]].concat(),
        original[..original.len() - 1].to_vec(),
    ];
    for damaged in damages {
        std::fs::write(&frames, &damaged).unwrap();
        let (store, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
        match &status {
            CacheStatus::Rebuilt(reason) => assert!(
                reason.contains("checksum mismatch") && reason.contains(".frames"),
                "{reason}"
            ),
            other => panic!("{other:?}"),
        }
        assert!((0..store.len()).all(|i| store.stored(i).unwrap() == built.stored(i).unwrap()));
        assert_eq!(std::fs::read(&frames).unwrap(), original, "rewritten");
    }
    // An unreadable header too.
    let header = file_with("json");
    std::fs::write(&header, b"{ not json").unwrap();
    let (_, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert!(
        matches!(status, CacheStatus::Rebuilt(ref r) if r.contains("unreadable")),
        "{status:?}"
    );
    let (_, status) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Loaded);
}

#[cfg(unix)]
#[test]
fn the_cache_does_not_depend_on_how_the_dataset_root_is_spelled() {
    let (tmp, root) = common::small_scene();
    let spec = stored_at(8, 6, InputMode::Rgb);
    let cache_dir = tmp.path().join("cache");
    let ds = Dataset::open(&root).unwrap();
    FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    // The same dataset through a link (as through a relative path or another mount point).
    let link = tmp.path().join("link");
    std::os::unix::fs::symlink(&root, &link).unwrap();
    let through_link = Dataset::open(&link).unwrap();
    let (_, status) = FrameStore::open_or_build(&through_link, Split::Train, &spec, &cache_dir).unwrap();
    assert_eq!(status, CacheStatus::Loaded);
}

#[test]
fn a_store_reads_its_frames_from_the_cache_file_and_errs_when_it_is_cut_short() {
    let (tmp, root) = common::small_scene();
    let spec = stored_at(8, 6, InputMode::Rgbd);
    let cache_dir = tmp.path().join("cache");
    let ds = Dataset::open(&root).unwrap();
    let (store, _) = FrameStore::open_or_build(&ds, Split::Train, &spec, &cache_dir).unwrap();
    let decoded = FrameStore::decode(&ds, Split::Train, &spec).unwrap();
    assert_eq!(store.size_bytes(), decoded.size_bytes());
    for i in 0..store.len() {
        assert_eq!(store.stored(i).unwrap(), decoded.stored(i).unwrap(), "frame {i}");
    }
    // The frames are read as asked: a file truncated under an open store is an error naming it.
    let data = common::file_with_ext(&cache_dir, "frames");
    std::fs::OpenOptions::new()
        .write(true)
        .open(&data)
        .unwrap()
        .set_len(10)
        .unwrap();
    let err = store.stored(2).unwrap_err().to_string();
    assert!(err.contains(data.file_name().unwrap().to_str().unwrap()), "{err}");
}
