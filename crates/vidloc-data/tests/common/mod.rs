//! Tiny datasets built in temporary directories for the tests.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use vidloc_data::sevenscenes::{
    color_file_name, depth_file_name, pose_file_name, sequence_dir_name, write_color_png, write_depth_png_mm,
    write_pose_txt, write_split_file,
};
use vidloc_geometry::{CamToWorld, Pose, Quat};

pub const W: u32 = 8;
pub const H: u32 = 6;

/// The pose of frame `i` of sequence `s`: camera centre `(s, i/10, 2)`, a small yaw.
pub fn pose(s: u32, i: usize) -> CamToWorld {
    let q = Quat::from_axis_angle([0.0, 1.0, 0.0], 0.1 * i as f64).unwrap();
    CamToWorld(Pose::new(q, [s as f64, i as f64 / 10.0, 2.0]))
}

/// A colour gradient that differs per frame.
pub fn color(i: usize) -> Vec<u8> {
    (0..W * H)
        .flat_map(|p| [(p * 5) as u8, (i * 40) as u8, 255 - (p * 3) as u8])
        .collect()
}

/// A depth ramp in metres with one invalid pixel.
pub fn depth(i: usize) -> Vec<f32> {
    (0..W * H)
        .map(|p| {
            if p == 0 {
                0.0
            } else {
                0.5 + p as f32 * 0.01 + i as f32 * 0.1
            }
        })
        .collect()
}

/// Writes a 7-Scenes scene: `train` and `test` sequence numbers, `frames` frames each.
pub fn sevenscenes(root: &Path, train: &[u32], test: &[u32], frames: usize) {
    write_split_file(&root.join("TrainSplit.txt"), train).unwrap();
    write_split_file(&root.join("TestSplit.txt"), test).unwrap();
    for &s in train.iter().chain(test) {
        let dir = root.join(sequence_dir_name(s));
        std::fs::create_dir_all(&dir).unwrap();
        for i in 0..frames {
            write_pose_txt(&dir.join(pose_file_name(i)), &pose(s, i)).unwrap();
            write_color_png(&dir.join(color_file_name(i)), W, H, &color(i)).unwrap();
            write_depth_png_mm(&dir.join(depth_file_name(i)), W, H, &depth(i)).unwrap();
        }
    }
}

/// A scene with train sequence 1 and test sequence 2, three frames each.
pub fn small_scene() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("scene");
    std::fs::create_dir_all(&root).unwrap();
    sevenscenes(&root, &[1], &[2], 3);
    (tmp, root)
}

/// The file of frame `i` of sequence `s` with the given suffix (`pose.txt`, `color.png`, …).
pub fn frame_file(root: &Path, s: u32, i: usize, suffix: &str) -> PathBuf {
    root.join(sequence_dir_name(s))
        .join(format!("frame-{i:06}.{suffix}"))
}

/// Overwrites the colour image of frame `i` of sequence `s` with grey `value`, after a pause
/// long enough for the file's modification time to differ (caches key on it).
pub fn repaint_color(root: &Path, s: u32, i: usize, value: u8) {
    std::thread::sleep(std::time::Duration::from_millis(20));
    let png = frame_file(root, s, i, "color.png");
    write_color_png(&png, W, H, &vec![value; (W * H * 3) as usize]).unwrap();
}

/// The one file in `dir` whose extension is `ext`.
pub fn file_with_ext(dir: &Path, ext: &str) -> PathBuf {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == ext))
        .unwrap()
}
