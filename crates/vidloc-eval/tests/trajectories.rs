//! The RobotCar trajectory figures with a toy model whose error is known: 1/T metres along x
//! with clips of T frames.

mod common;

use std::path::PathBuf;

use common::assert_png;
use vidloc_data::{Dataset, Frame, Layout, Sequence, Split};
use vidloc_eval::EvalError;
use vidloc_eval::pipeline::PoseRegressor;
use vidloc_eval::plots::PlotStyle;
use vidloc_eval::trajectories::{TrajectorySpec, trajectory_study};
use vidloc_geometry::{CamToWorld, Pose, Quat};

struct Toy;
impl PoseRegressor for Toy {
    fn predict(&self, seq: &Sequence, window: Option<usize>) -> Result<Vec<CamToWorld>, EvalError> {
        let dx = 1.0 / window.unwrap_or(1) as f64;
        Ok(seq
            .frames
            .iter()
            .map(|f| {
                let t = f.pose.position();
                CamToWorld(Pose::new(f.pose.orientation(), [t[0] + dx, t[1], t[2]]))
            })
            .collect())
    }
}

/// Two test sequences along a 40 m × 3 m street.
fn street() -> Dataset {
    let seq = |name: &str, n: usize| Sequence {
        lens: None,
        name: name.into(),
        split: Split::Test,
        frames: (0..n)
            .map(|i| Frame {
                color: PathBuf::from(format!("{name}/{i}.png")),
                depth: None,
                pose: CamToWorld(Pose::new(
                    Quat::IDENTITY,
                    [40.0 * i as f64 / n as f64, 3.0 * (i as f64 * 0.1).sin(), 0.0],
                )),
                index: i,
                timestamp: i as f64 * 0.1,
                sequence: name.into(),
                split: Split::Test,
            })
            .collect(),
    };
    Dataset {
        root: PathBuf::from("street"),
        name: "street".into(),
        layout: Layout::RobotCar,
        sequences: vec![seq("2014-12-05-08-38-33", 120), seq("2014-12-06-20-19-33", 150)],
        depth_intrinsics: None,
        color_intrinsics: None,
        color_distortion: None,
        units: vidloc_data::LengthUnit::Metres,
        metric_scale: None,
    }
}

#[test]
fn figures_and_their_csv_for_every_test_sequence() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("traj");
    let mut seen = Vec::new();
    let study = trajectory_study(
        "VidLoc",
        &Toy,
        &street(),
        &TrajectorySpec {
            lengths: vec![10, 20, 50, 100, 200],
            distribution_at: 100,
        },
        &out,
        &PlotStyle::detect(),
        |t| seen.push(t),
    )
    .unwrap();
    assert_eq!(seen, [10, 20, 50, 100]);
    assert_eq!(study.cdf_length, 100);
    assert_eq!(
        study.notes,
        ["window length 200 skipped: the shortest test sequence has 120 frames"]
    );
    for (row, t) in study.rows.iter().zip([10.0, 20.0, 50.0, 100.0]) {
        assert!((row.metrics.median_translation_m.unwrap() - 1.0 / t).abs() < 1e-9);
        assert_eq!(row.metrics.frames, 270);
    }
    for f in [
        "trajectory_2014-12-05-08-38-33.png",
        "trajectory_2014-12-06-20-19-33.png",
        "error_cdf_T100.png",
        "error_histogram_T100.png",
    ] {
        assert_png(&out.join(f));
    }
    // Per traversal a figure (PNG and SVG) and its CSV; the CDF and histogram (PNG and SVG), three
    // CSVs; the table (CSV and Markdown).
    assert_eq!(study.files.len(), 2 * 3 + 7 + 2);
    for f in &study.files {
        assert!(f.is_file(), "{} recorded but missing", f.display());
    }
    let csv = std::fs::read_to_string(out.join("trajectory_2014-12-05-08-38-33.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "frame,timestamp,gt_x,gt_y,gt_z,t10_x,t10_y,t10_z,t20_x,t20_y,t20_z,t50_x,t50_y,t50_z,t100_x,t100_y,t100_z"
    );
    assert_eq!(lines.len(), 121);
    assert_eq!(
        lines[1],
        "0,0.000000,0.000000,0.000000,0.000000,0.100000,0.000000,0.000000,0.050000,0.000000,0.000000,0.020000,0.000000,0.000000,0.010000,0.000000,0.000000"
    );
    // Every frame 1/100 m off: the CDF reaches 1 at 0.01 m, the histogram holds every frame.
    let cdf = std::fs::read_to_string(out.join("error_cdf_T100.csv")).unwrap();
    assert_eq!(cdf.lines().count(), 271);
    assert_eq!(cdf.lines().last().unwrap(), "0.010000,1.000000");
    let hist = std::fs::read_to_string(out.join("error_histogram_T100.csv")).unwrap();
    let total: f64 = hist
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap())
        .sum();
    assert!((total - 1.0).abs() < 1e-6, "{total}");
    let md = std::fs::read_to_string(out.join("trajectories.md")).unwrap();
    assert!(
        md.contains("| 100 | 270 | 0.010 m |") && md.contains("Note: window length 200"),
        "{md}"
    );
}

#[test]
fn the_distribution_falls_back_to_the_longest_usable_window() {
    let dir = tempfile::tempdir().unwrap();
    let study = trajectory_study(
        "VidLoc",
        &Toy,
        &street(),
        &spec(&[10, 20]),
        dir.path(),
        &PlotStyle { labels: false },
        |_| {},
    )
    .unwrap();
    assert_eq!(study.cdf_length, 20);
    assert!(study.notes[0].contains("drawn at T=20"), "{:?}", study.notes);
    assert!(dir.path().join("error_cdf_T20.csv").is_file());
    let e = trajectory_study(
        "VidLoc",
        &Toy,
        &street(),
        &spec(&[500]),
        dir.path(),
        &PlotStyle { labels: false },
        |_| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no window length fits"), "{e}");
}

fn spec(lengths: &[usize]) -> TrajectorySpec {
    TrajectorySpec {
        lengths: lengths.to_vec(),
        ..TrajectorySpec::default()
    }
}
