//! Units of own captures: a COLMAP model or a transforms.json is unscaled unless `split.txt`
//! gives `scale F`, which multiplies every camera position; `vidloc dataset info` says which.

mod common;

use std::path::Path;

use vidloc_data::summary::summarize;
use vidloc_data::{Dataset, LengthUnit, Split};

/// A COLMAP root with four images of one walk, camera centres `(−2i, 0, −1)` (t = (2i, 0, 1)).
fn colmap(root: &Path) {
    std::fs::create_dir_all(root.join("sparse/0")).unwrap();
    std::fs::write(root.join("sparse/0/cameras.txt"), "1 SIMPLE_PINHOLE 8 6 7 4 3\n").unwrap();
    let mut images = String::from("# IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME\n");
    let dir = root.join("images/walk");
    std::fs::create_dir_all(&dir).unwrap();
    for i in 0..4 {
        let name = format!("{i:03}.png");
        vidloc_data::sevenscenes::write_color_png(&dir.join(&name), 8, 6, &[128; 8 * 6 * 3]).unwrap();
        images += &format!("{} 1 0 0 0 {} 0 1 1 walk/{name}\n\n", i + 1, 2 * i);
    }
    std::fs::write(root.join("sparse/0/images.txt"), images).unwrap();
}

fn positions(ds: &Dataset) -> Vec<[f64; 3]> {
    ds.frames(Split::Train).map(|f| f.pose.position()).collect()
}

#[test]
fn own_data_is_unscaled_without_a_scale() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    colmap(&root);
    let ds = Dataset::open(&root).unwrap();
    assert_eq!((ds.units, ds.metric_scale), (LengthUnit::Unscaled, None));
    assert_eq!(positions(&ds)[3], [-6.0, 0.0, -1.0]);
    let info = summarize(&ds).render();
    assert!(
        info.contains(
            "spatial extent    6.00 x 0.00 x 0.00 units (unscaled: no metric scale; add `scale F` to split.txt)"
        ),
        "{info}"
    );
    assert!(info.contains("z [-1.00, -1.00] units)"), "{info}");
    assert!(!info.contains("m x"), "{info}");
    assert!(
        info.contains("colour lens       pinhole (no distortion)"),
        "{info}"
    );
}

#[test]
fn split_txt_scale_multiplies_every_position_and_makes_metres() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    colmap(&root);
    std::fs::write(
        root.join("split.txt"),
        "# 1 model unit = 0.25 m\nscale 0.25\nchunk 2\n",
    )
    .unwrap();
    let ds = Dataset::open(&root).unwrap();
    assert_eq!((ds.units, ds.metric_scale), (LengthUnit::Metres, Some(0.25)));
    assert_eq!(
        positions(&ds),
        [
            [0.0, 0.0, -0.25],
            [-0.5, 0.0, -0.25],
            [-1.0, 0.0, -0.25],
            [-1.5, 0.0, -0.25]
        ]
    );
    // Orientations are untouched.
    let unscaled = {
        std::fs::write(root.join("split.txt"), "chunk 2\n").unwrap();
        Dataset::open(&root).unwrap()
    };
    for (a, b) in ds.frames(Split::Train).zip(unscaled.frames(Split::Train)) {
        assert_eq!(a.pose.orientation(), b.pose.orientation());
    }
    std::fs::write(root.join("split.txt"), "scale 0.25\n").unwrap();
    let ds = Dataset::open(&root).unwrap();
    let info = summarize(&ds).render();
    assert!(info.contains("spatial extent    1.5m x 0m x 0m  ("), "{info}");
    assert!(info.contains("metric scale      0.25 m per model unit"), "{info}");
    assert!(!info.contains("unscaled"), "{info}");
}

#[test]
fn transforms_json_is_unscaled_and_takes_a_scale() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("nerf");
    std::fs::create_dir_all(root.join("images")).unwrap();
    vidloc_data::sevenscenes::write_color_png(&root.join("images/0001.png"), 8, 6, &[9; 8 * 6 * 3]).unwrap();
    std::fs::write(
        root.join("transforms.json"),
        "{\"fl_x\": 7, \"frames\": [{\"file_path\": \"images/0001.png\", \"transform_matrix\": \
         [[1, 0, 0, 4], [0, 1, 0, 2], [0, 0, 1, -2], [0, 0, 0, 1]]}]}",
    )
    .unwrap();
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.units, LengthUnit::Unscaled);
    std::fs::write(root.join("split.txt"), "scale 1.5\n").unwrap();
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(ds.units, LengthUnit::Metres);
    assert_eq!(positions(&ds), [[6.0, 3.0, -3.0]]);
}

#[test]
fn bad_scale_lines_name_split_txt_and_the_line() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("garden");
    colmap(&root);
    let split = root.join("split.txt");
    for (text, reason) in [
        ("scale 0\n", "'scale 0': expected a positive finite number"),
        ("scale -2\n", "'scale -2': expected a positive finite number"),
        ("scale inf\n", "'scale inf': expected a positive finite number"),
        ("scale big\n", "'scale big': expected a positive finite number"),
        ("scale\n", "'scale': expected a positive finite number"),
        ("scale 1 2\n", "'scale 1 2': expected two fields"),
    ] {
        std::fs::write(&split, format!("# c\n{text}")).unwrap();
        let e = Dataset::open(&root).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}:2: {reason}", split.display())),
            "{text}: {e}"
        );
    }
    std::fs::write(&split, "scale 2\nchunk 2\nscale 3\n").unwrap();
    let e = Dataset::open(&root).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:3: a second 'scale' line (the first is line 1)",
            split.display()
        )
    );
}

#[test]
fn other_layouts_are_in_metres() {
    let (_tmp, root) = common::small_scene();
    let ds = Dataset::open(&root).unwrap();
    assert_eq!(
        (ds.units, ds.metric_scale, ds.color_distortion),
        (LengthUnit::Metres, None, None)
    );
    let info = summarize(&ds).render();
    assert!(info.contains("spatial extent    1m x 0.2m x 0m  ("), "{info}");
    assert!(!info.contains("colour lens"), "{info}");
}
