//! Cambridge Landmarks lists: header, field count, sequence grouping and the pose convention.

mod common;

use std::path::Path;

use vidloc_data::sevenscenes::write_color_png;
use vidloc_data::{Dataset, Layout, Split};

const HEADER: &str = "Visual Landmark Dataset V1\nImageFile, Camera Position [X Y Z W P Q R]\n\n";
/// 90° about y: w = cos 45°, q = sin 45°.
const Q90Y: &str = "0.7071068 0 0.7071068 0";

fn scene(root: &Path, train: &str, test: &str) {
    for seq in ["seq1", "seq2", "seq5"] {
        std::fs::create_dir_all(root.join(seq)).unwrap();
        for n in [1, 2, 3] {
            let path = root.join(seq).join(format!("frame{n:05}.png"));
            write_color_png(&path, common::W, common::H, &common::color(n)).unwrap();
        }
    }
    std::fs::write(root.join("dataset_train.txt"), format!("{HEADER}{train}")).unwrap();
    std::fs::write(root.join("dataset_test.txt"), format!("{HEADER}{test}")).unwrap();
}

#[test]
fn frames_are_grouped_by_sequence_and_ordered_by_number() {
    let tmp = tempfile::tempdir().unwrap();
    let train = format!(
        "seq2/frame00003.png 3 0 0 1 0 0 0\nseq1/frame00002.png 1.5 -2 30.25 {Q90Y}\nseq2/frame00001.png 1 0 0 1 0 0 0\n"
    );
    let test = "seq5/frame00001.png 0 0 0 1 0 0 0\r\n".to_string();
    scene(tmp.path(), &train, &test);
    let ds = Dataset::open(tmp.path()).unwrap();
    assert_eq!(ds.layout, Layout::Cambridge);
    let names: Vec<(&str, Split, Vec<usize>)> = ds
        .sequences
        .iter()
        .map(|s| {
            (
                s.name.as_str(),
                s.split,
                s.frames.iter().map(|f| f.index).collect(),
            )
        })
        .collect();
    assert_eq!(
        names,
        vec![
            ("seq1", Split::Train, vec![2]),
            ("seq2", Split::Train, vec![1, 3]),
            ("seq5", Split::Test, vec![1])
        ]
    );
    let f = &ds.sequences[0].frames[0];
    assert_eq!(f.color, tmp.path().join("seq1/frame00002.png"));
    assert_eq!(f.pose.position(), [1.5, -2.0, 30.25]);
    // The file's quaternion rotates world into camera by +90° about y; the camera-to-world
    // orientation is the inverse, taking the optical axis (0,0,1) to R_y(−90°)·(0,0,1) = (−1,0,0).
    let axis = f.pose.orientation().rotate([0.0, 0.0, 1.0]);
    for (a, e) in axis.iter().zip([-1.0, 0.0, 0.0]) {
        assert!((a - e).abs() < 1e-6, "{axis:?}");
    }
    assert!(f.depth.is_none());
}

#[test]
fn line_with_wrong_field_count() {
    let tmp = tempfile::tempdir().unwrap();
    let train = "seq1/frame00001.png 1 0 0 1 0 0 0\nseq1/frame00002.png 1 0 0 1 0 0\n";
    scene(tmp.path(), train, "seq5/frame00001.png 0 0 0 1 0 0 0\n");
    let e = Dataset::open(tmp.path()).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:5: expected 8 fields (image X Y Z W P Q R), found 7",
            tmp.path().join("dataset_train.txt").display()
        )
    );
}

#[test]
fn missing_image_and_missing_list() {
    let tmp = tempfile::tempdir().unwrap();
    scene(
        tmp.path(),
        "seq1/frame00009.png 1 0 0 1 0 0 0\n",
        "seq5/frame00001.png 0 0 0 1 0 0 0\n",
    );
    let e = Dataset::open(tmp.path()).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:4: image ",
            tmp.path().join("dataset_train.txt").display()
        )),
        "{e}"
    );
    assert!(e.ends_with("frame00009.png does not exist"), "{e}");
    std::fs::remove_file(tmp.path().join("dataset_test.txt")).unwrap();
    let e = Dataset::open(tmp.path()).unwrap_err().to_string();
    assert!(e.contains("dataset_test.txt: missing frame list"), "{e}");
}
