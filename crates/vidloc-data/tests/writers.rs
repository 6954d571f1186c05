//! The 7-Scenes writers produce files the reader (and the format's definition) accept.

use vidloc_data::image::{image_header, load_depth_m, load_rgb};
use vidloc_data::sevenscenes::{
    read_pose_txt, read_split_file, write_color_png, write_depth_png_mm, write_pose_txt, write_split_file,
};
use vidloc_geometry::{CamToWorld, Pose, Quat};

#[test]
fn pose_round_trips_through_pose_txt() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame-000000.pose.txt");
    let q = Quat::from_axis_angle([0.3, -0.5, 0.8], 1.2).unwrap();
    let pose = CamToWorld(Pose::new(q, [1.25, -0.5, 3.0]));
    write_pose_txt(&path, &pose).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| r.split('\t').count() == 4));
    assert_eq!(
        rows[3]
            .split('\t')
            .map(|v| v.parse::<f64>().unwrap())
            .collect::<Vec<_>>(),
        vec![0.0, 0.0, 0.0, 1.0]
    );
    let back = read_pose_txt(&path).unwrap();
    assert!((back.position()[0] - 1.25).abs() < 1e-9);
    assert!(vidloc_geometry::rotation_error_deg(back.orientation(), q) < 1e-4);
    // No temporary file is left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn depth_png_is_16_bit_millimetres_with_65535_for_invalid() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frame-000000.depth.png");
    let depth = [1.0f32, 0.0, f32::NAN, 2.3456, -1.0, 70.0];
    write_depth_png_mm(&path, 3, 2, &depth).unwrap();
    let h = image_header(&path).unwrap();
    assert_eq!((h.width, h.height, h.channels, h.bits_per_channel), (3, 2, 1, 16));
    let raw = ::image::open(&path).unwrap().into_luma16().into_raw();
    assert_eq!(raw, vec![1000, 65535, 65535, 2346, 65535, 65535]);
    let back = load_depth_m(&path).unwrap();
    assert_eq!(back.data, vec![1.0, 0.0, 0.0, 2.346, 0.0, 0.0]);
    assert_eq!(back.mask(), vec![1, 0, 0, 1, 0, 0]);
    assert!(write_depth_png_mm(&path, 4, 2, &depth).is_err());
}

#[test]
fn colour_png_and_split_file_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c.png");
    let rgb: Vec<u8> = (0..2 * 3 * 3).map(|v| (v * 13) as u8).collect();
    write_color_png(&png, 2, 3, &rgb).unwrap();
    let back = load_rgb(&png).unwrap();
    assert_eq!((back.width, back.height, back.data.clone()), (2, 3, rgb));
    let split = dir.path().join("TrainSplit.txt");
    write_split_file(&split, &[1, 3, 12]).unwrap();
    assert_eq!(
        std::fs::read_to_string(&split).unwrap(),
        "sequence1\nsequence3\nsequence12\n"
    );
    let entries: Vec<u32> = read_split_file(&split)
        .unwrap()
        .into_iter()
        .map(|(_, n)| n)
        .collect();
    assert_eq!(entries, vec![1, 3, 12]);
}
