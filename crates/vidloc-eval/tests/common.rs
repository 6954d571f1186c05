//! Small builders shared by the tests.
#![allow(dead_code)]

use vidloc_eval::plots::{PlotStyle, plot_density, plot_window_study};
use vidloc_eval::uncertainty::{FrameMixture, MixtureComponent};
use vidloc_eval::window::window_study;
use vidloc_eval::write_scene_outputs;
use vidloc_eval::{FrameResult, MethodResult, SequenceResult};
use vidloc_geometry::{CamToWorld, Pose, Quat};

pub fn pose(q: Quat, t: [f64; 3]) -> CamToWorld {
    CamToWorld(Pose::new(q, t))
}

pub fn yaw(deg: f64) -> Quat {
    Quat::from_axis_angle([0.0, 0.0, 1.0], deg.to_radians()).unwrap()
}

/// A sequence at 30 fps from (truth, estimate) pairs.
pub fn sequence(name: &str, frames: &[(CamToWorld, Option<CamToWorld>)]) -> SequenceResult {
    SequenceResult {
        sequence: name.to_string(),
        frames: frames
            .iter()
            .enumerate()
            .map(|(i, (truth, estimate))| FrameResult {
                index: i,
                timestamp: i as f64 / 30.0,
                truth: *truth,
                estimate: *estimate,
            })
            .collect(),
    }
}

pub fn method(name: &str, sequences: Vec<SequenceResult>) -> MethodResult {
    MethodResult {
        method: name.to_string(),
        sequences,
    }
}

/// Check a PNG exists and has content.
pub fn assert_png(path: &std::path::Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        path.display()
    );
    assert!(bytes.len() > 2000, "{} is suspiciously small", path.display());
}

/// Draw every figure kind into `dir`.
pub fn draw_everything(dir: &std::path::Path, style: &PlotStyle) {
    let frames: Vec<_> = (0..60)
        .map(|i| {
            let t = i as f64 / 30.0;
            let truth = pose(yaw(200.0 * t), [t, (3.0 * t).sin(), 0.1 * t]);
            let est = pose(yaw(200.0 * t + 3.0), [t + 0.05, (3.0 * t).sin() - 0.04, 0.1 * t]);
            (truth, if i % 7 == 3 { None } else { Some(est) })
        })
        .collect();
    let a = method("PoseNet", vec![sequence("seq-01", &frames)]);
    let b = method(
        "VidLoc",
        vec![sequence(
            "seq-01",
            &frames.iter().map(|(t, _)| (*t, Some(*t))).collect::<Vec<_>>(),
        )],
    );
    let out = write_scene_outputs(dir, &[a.clone(), b.clone()], style).unwrap();
    assert_eq!(out.plots.len(), 4);
    for (p, _) in &out.plots {
        assert_png(&dir.join(p));
    }
    for p in &out.pose_logs {
        assert!(dir.join(p).is_file());
    }
    let mix: Vec<FrameMixture> = frames
        .iter()
        .enumerate()
        .map(|(i, (t, _))| FrameMixture {
            sequence: "seq-01".into(),
            index: i,
            timestamp: i as f64 / 30.0,
            truth: t.position(),
            components: vec![
                MixtureComponent {
                    weight: 0.7,
                    mean: t.position(),
                    sigma: [0.1; 3],
                },
                MixtureComponent {
                    weight: 0.3,
                    mean: [0.5, 1.0, 0.0],
                    sigma: [0.3; 3],
                },
            ],
        })
        .collect();
    plot_density(&dir.join("density.png"), &mix, 0, style).unwrap();
    assert_png(&dir.join("density.png"));
    let full = |m: &vidloc_eval::MethodResult| {
        let mut m = m.clone();
        for f in &mut m.sequences[0].frames {
            f.estimate.get_or_insert(f.truth);
        }
        m
    };
    let rows = window_study(&[(1, full(&a)), (10, b)]).unwrap();
    plot_window_study(&dir.join("window.png"), &rows, None, style).unwrap();
    assert_png(&dir.join("window.png"));
}
