//! `export_tum`: a 7-Scenes scene exported as TUM folders reads back as the same frames (poses,
//! colour bytes, depth in metres with 0 = no reading, intrinsics, splits), and an export never
//! overwrites or leaves something that looks complete.

mod common;

use common::*;
use vidloc_data::image::{load_depth_m, load_depth_scaled};
use vidloc_data::tum_export::{TUM_DEPTH_UNITS_PER_METRE, export_tum};
use vidloc_data::{Dataset, Layout, Split};
use vidloc_geometry::frame_error;

#[test]
fn exported_scene_reads_back_as_the_same_frames() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("scene");
    std::fs::create_dir_all(&root).unwrap();
    // Two training sequences (so one TUM folder holds two walks) and one test sequence.
    sevenscenes(&root, &[1, 2], &[3], 4);
    let src = Dataset::open(&root).unwrap();
    let out = tmp.path().join("tum");
    let done = export_tum(&src, &out).unwrap();
    assert_eq!(done.splits.len(), 2);
    assert_eq!((done.splits[0].0, done.splits[0].2), (Split::Train, 8));
    assert_eq!((done.splits[1].0, done.splits[1].2), (Split::Test, 4));
    assert_eq!(done.depth_out_of_range, 0);
    assert!(!tmp.path().join("tum.partial").exists());

    let back = Dataset::open(&out).unwrap();
    assert_eq!(back.layout, Layout::Tum);
    assert_eq!(back.depth_intrinsics, src.depth_intrinsics);
    for split in Split::ALL {
        let a: Vec<_> = src.frames(split).collect();
        let b: Vec<_> = back.frames(split).collect();
        assert_eq!(a.len(), b.len(), "{split}");
        for (fa, fb) in a.iter().zip(&b) {
            let e = frame_error(&fa.pose, &fb.pose);
            assert!(e.translation_m < 1e-8 && e.rotation_deg < 1e-6, "{e:?}");
            assert_eq!(
                std::fs::read(&fa.color).unwrap(),
                std::fs::read(&fb.color).unwrap()
            );
            let da = load_depth_m(fa.depth.as_ref().unwrap()).unwrap();
            let db = load_depth_scaled(fb.depth.as_ref().unwrap(), TUM_DEPTH_UNITS_PER_METRE).unwrap();
            assert_eq!((da.width, da.height), (db.width, db.height));
            for (x, y) in da.data.iter().zip(&db.data) {
                // Millimetres are exact in fifths of a millimetre; no reading stays no reading.
                assert!((x - y).abs() < 1e-6, "{x} vs {y}");
            }
        }
    }
    // The source's invalid pixel (65535 in 7-Scenes) is 0 in the TUM depth PNG itself.
    let first = back.frames(Split::Test).next().unwrap();
    let raw = ::image::open(first.depth.as_ref().unwrap())
        .unwrap()
        .into_luma16();
    assert_eq!(raw.get_pixel(0, 0).0[0], 0);
    assert_eq!(
        raw.get_pixel(1, 0).0[0],
        ((0.5 + 0.01 + 0.0) * TUM_DEPTH_UNITS_PER_METRE).round() as u16
    );
    // Timestamps leave a gap between the two walks of the training folder.
    let train: Vec<_> = back.frames(Split::Train).collect();
    assert!(train[4].timestamp - train[3].timestamp > 0.5);
    assert!((train[1].timestamp - train[0].timestamp - 1.0 / 30.0).abs() < 1e-5);
}

#[test]
fn export_refuses_an_existing_output_and_names_it() {
    let (tmp, root) = small_scene();
    let out = tmp.path().join("exists");
    std::fs::create_dir_all(&out).unwrap();
    let err = export_tum(&Dataset::open(&root).unwrap(), &out).unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("exists") && msg.contains("already exists"), "{msg}");
    assert!(
        std::fs::read_dir(&out).unwrap().next().is_none(),
        "nothing written into it"
    );
}
