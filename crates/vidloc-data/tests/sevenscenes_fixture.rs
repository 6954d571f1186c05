//! Reads the real 7-Scenes "stairs" sample and checks what the reader returns against the files,
//! parsed independently here.

use std::path::{Path, PathBuf};

use vidloc_data::{Dataset, Layout, Split, image};

fn fixture() -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/fixtures/7scenes-stairs-sample"
    ))
}

/// The 16 numbers of a pose file, parsed without the library.
fn raw_matrix(path: &Path) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}

fn split_lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect()
}

#[test]
fn splits_and_sequences_match_the_split_files() {
    let ds = Dataset::open(&fixture()).unwrap();
    assert_eq!(ds.layout, Layout::SevenScenes);
    assert_eq!(ds.name, "7scenes-stairs-sample");
    for (file, split) in [("TrainSplit.txt", Split::Train), ("TestSplit.txt", Split::Test)] {
        let mut expected: Vec<String> = split_lines(&fixture().join(file))
            .iter()
            .map(|l| {
                format!(
                    "seq-{:02}",
                    l.trim_start_matches("sequence").parse::<u32>().unwrap()
                )
            })
            .collect();
        expected.sort();
        let got: Vec<String> = ds.sequences(split).map(|s| s.name.clone()).collect();
        assert_eq!(got, expected, "{split}");
    }
    assert_eq!(ds.frame_count(Split::Train) + ds.frame_count(Split::Test), 12);
    for seq in &ds.sequences {
        let indices: Vec<usize> = seq.frames.iter().map(|f| f.index).collect();
        assert_eq!(indices, vec![0, 1, 2]);
        for f in &seq.frames {
            assert_eq!(f.sequence, seq.name);
            assert_eq!(f.split, seq.split);
            assert!((f.timestamp - f.index as f64 / 30.0).abs() < 1e-12);
        }
    }
}

#[test]
fn poses_match_the_pose_files() {
    let ds = Dataset::open(&fixture()).unwrap();
    for f in Split::ALL.iter().flat_map(|&s| ds.frames(s)) {
        let pose_file = f.color.to_string_lossy().replace(".color.jpg", ".pose.txt");
        let m = raw_matrix(Path::new(&pose_file));
        assert_eq!(m.len(), 16);
        let t = f.pose.position();
        for r in 0..3 {
            assert!(
                (t[r] - m[4 * r + 3]).abs() < 1e-12,
                "{pose_file} translation row {r}"
            );
        }
        // The rotation read back as a matrix equals the file's block up to the block's own drift
        // from orthonormality (≤ 1.5e-4 in this sample).
        let rot = f.pose.orientation().to_matrix();
        for r in 0..3 {
            for c in 0..3 {
                assert!((rot[r][c] - m[4 * r + c]).abs() < 1e-3, "{pose_file} R[{r}][{c}]");
            }
        }
    }
}

#[test]
fn images_decode_at_the_sizes_the_files_declare() {
    let ds = Dataset::open(&fixture()).unwrap();
    let f = ds.frames(Split::Train).next().unwrap();
    let rgb = image::load_rgb(&f.color).unwrap();
    assert_eq!((rgb.width, rgb.height), (640, 480));
    assert_eq!(rgb.data.len(), 640 * 480 * 3);
    let depth = image::load_depth_m(f.depth.as_ref().unwrap()).unwrap();
    assert_eq!((depth.width, depth.height), (640, 480));
    // Kinect depth of an indoor scene: valid readings between 0.3 m and 10 m, some pixels invalid.
    let valid: Vec<f32> = depth.data.iter().copied().filter(|&d| d > 0.0).collect();
    assert!(valid.len() > 640 * 480 / 2);
    assert!(valid.iter().all(|&d| (0.3..10.0).contains(&d)));
    let k = ds.depth_intrinsics.unwrap();
    assert_eq!(
        (k.fx, k.fy, k.cx, k.cy, k.width, k.height),
        (585.0, 585.0, 320.0, 240.0, 640, 480)
    );
}

#[test]
fn raw_depth_values_are_millimetres() {
    // Independent decode of one depth pixel through the `image` crate at 16 bits.
    let ds = Dataset::open(&fixture()).unwrap();
    let f = ds.frames(Split::Test).next().unwrap();
    let path = f.depth.as_ref().unwrap();
    let raw = ::image::open(path).unwrap().into_luma16();
    let ours = image::load_depth_m(path).unwrap();
    for (i, &v) in raw.as_raw().iter().enumerate().step_by(997) {
        let expected = if v == 0 || v == 65535 {
            0.0
        } else {
            v as f32 / 1000.0
        };
        assert_eq!(ours.data[i], expected);
    }
}
