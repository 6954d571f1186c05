//! Translation errors of an unscaled dataset (COLMAP / transforms.json without `scale F`) are
//! labelled `units`, not `m`; the numbers are unchanged.

mod common;
use common::*;
use vidloc_data::LengthUnit;
use vidloc_eval::uncertainty::{Calibration, calibration_markdown, calibration_markdown_in};
use vidloc_eval::{MetricsFile, SceneInfo, format_cell_in, format_extent_in, markdown_table, scene_info};
use vidloc_geometry::Quat;

#[test]
fn unscaled_table_cells_and_extent_say_units() {
    assert_eq!(
        format_cell_in(Some(0.2512), Some(5.34), LengthUnit::Unscaled),
        "0.25 units, 5.3°"
    );
    assert_eq!(
        format_cell_in(Some(0.2512), Some(5.34), LengthUnit::Metres),
        "0.25m, 5.3°"
    );
    assert_eq!(
        format_extent_in([2.5, 2.0, 1.5], LengthUnit::Unscaled),
        "2.5x2x1.5 units"
    );
    let t = pose(Quat::IDENTITY, [0.0; 3]);
    let off = pose(yaw(10.0), [0.3, 0.0, 0.0]);
    let mut metrics = MetricsFile::default();
    for scene in ["garden", "room"] {
        metrics.add_scene(
            scene,
            &[method(
                "PoseNet",
                vec![sequence("s", &[(t, Some(off)), (t, Some(off))])],
            )],
        );
    }
    let garden = SceneInfo {
        name: "garden".into(),
        train_frames: 10,
        test_frames: 2,
        extent_m: [2.5, 2.0, 1.5],
        units: LengthUnit::Unscaled,
    };
    let room = SceneInfo {
        name: "room".into(),
        units: LengthUnit::Metres,
        ..garden.clone()
    };
    let table = markdown_table(&[garden, room], &["PoseNet".into()], &metrics);
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(
        lines[2],
        "| garden | 10 | 2 | 2.5x2x1.5 units | 0.30 units, 10.0° |"
    );
    assert_eq!(lines[3], "| room | 10 | 2 | 2.5x2x1.5m | 0.30m, 10.0° |");
    // An average over scenes of different units is not in metres.
    assert_eq!(lines[4], "| Average | | | | 0.30 units, 10.0° |");
}

#[test]
fn an_unscaled_calibration_table_says_units() {
    let c = Calibration {
        frames: 3,
        mean_nll_nats: 1.0,
        axis_within_1sigma_pct: [60.0; 3],
        axis_within_2sigma_pct: [90.0; 3],
        ball_within_1sigma_pct: 60.0,
        ball_within_2sigma_pct: 90.0,
        median_top_sigma_m: [0.1, 0.2, 0.3],
    };
    assert!(calibration_markdown(&c).contains("| 0.100 / 0.200 / 0.300 m | |"));
    let unscaled = calibration_markdown_in(&c, LengthUnit::Unscaled);
    assert!(
        unscaled.contains("| 0.100 / 0.200 / 0.300 units | |"),
        "{unscaled}"
    );
}

#[test]
fn scene_info_carries_the_datasets_unit() {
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
    let ds = vidloc_data::Dataset::open(&root).unwrap();
    assert_eq!(scene_info(&ds).units, LengthUnit::Unscaled);
    std::fs::write(root.join("split.txt"), "scale 2\n").unwrap();
    let ds = vidloc_data::Dataset::open(&root).unwrap();
    assert_eq!(scene_info(&ds).units, LengthUnit::Metres);
}
