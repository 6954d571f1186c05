//! The six pose coordinates against time — x, y, z (m) and roll, pitch, yaw (°) — ground truth
//! against each method, for one sequence (the layout of the paper's RobotCar figure).

use std::path::Path;

use plotters::prelude::*;

use super::{
    PlotStyle, chart_builder, draw_legend, draw_mesh, legend_line, method_color, padded_range, render,
    sequence_of_each_method,
};
use crate::euler::{roll_pitch_yaw_deg, unwrap_deg};
use crate::{EvalError, MethodResult, SequenceResult};
use vidloc_geometry::CamToWorld;

/// Timestamped `[x, y, z, roll, pitch, yaw]` of a series of poses.
type Coordinates = Vec<(f64, [f64; 6])>;

/// Per-frame `[x, y, z, roll, pitch, yaw]` series (angles unwrapped) of the estimates or the truth.
fn coordinates(s: &SequenceResult, truth: bool) -> Coordinates {
    let poses: Vec<(f64, CamToWorld)> = s
        .frames
        .iter()
        .filter_map(|f| {
            if truth {
                Some((f.timestamp, f.truth))
            } else {
                f.estimate.map(|e| (f.timestamp, e))
            }
        })
        .collect();
    pose_coordinates(&poses)
}

/// `[x, y, z, roll, pitch, yaw]` (angles unwrapped) of timestamped poses.
fn pose_coordinates(poses: &[(f64, CamToWorld)]) -> Coordinates {
    let rpy: Vec<[f64; 3]> = poses
        .iter()
        .map(|(_, p)| roll_pitch_yaw_deg(p.orientation()))
        .collect();
    let unwrapped: Vec<Vec<f64>> = (0..3)
        .map(|a| unwrap_deg(&rpy.iter().map(|v| v[a]).collect::<Vec<_>>()))
        .collect();
    poses
        .iter()
        .enumerate()
        .map(|(i, (t, p))| {
            let x = p.position();
            (
                *t,
                [
                    x[0],
                    x[1],
                    x[2],
                    unwrapped[0][i],
                    unwrapped[1][i],
                    unwrapped[2][i],
                ],
            )
        })
        .collect()
}

/// Plot the six coordinates of `sequence` for every method, one panel each.
pub fn plot_pose_axes(
    path: &Path,
    sequence: &str,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let seqs = sequence_of_each_method(methods, sequence, "pose axes")?;
    let first = seqs[0].1;
    let gt = coordinates(first, true);
    let est: Vec<_> = seqs
        .iter()
        .map(|(m, s)| (m.method.as_str(), coordinates(s, false)))
        .collect();
    draw_axes(path, sequence, &gt, &est, style)
}

/// Plot the six coordinates of one method's estimated trajectory `poses` (timestamp, pose),
/// without ground truth.
pub fn plot_estimated_axes(
    path: &Path,
    title: &str,
    method: &str,
    poses: &[(f64, CamToWorld)],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    draw_axes(path, title, &[], &[(method, pose_coordinates(poses))], style)
}

/// The six panels: every series of `est` (name, coordinates) over the black ground truth `gt`
/// (none drawn when empty).
fn draw_axes(
    path: &Path,
    sequence: &str,
    gt: &[(f64, [f64; 6])],
    est: &[(&str, Coordinates)],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let times = gt
        .iter()
        .chain(est.iter().flat_map(|(_, e)| e.iter()))
        .map(|(t, _)| *t);
    let tr = padded_range(times);
    let names = ["x (m)", "y (m)", "z (m)", "roll (°)", "pitch (°)", "yaw (°)"];
    render(path, (1200, 1000), |root| {
        let panels = root.split_evenly((3, 2));
        // Column-major: left column positions, right column angles.
        for (i, area) in panels.iter().enumerate() {
            let c = (i % 2) * 3 + i / 2;
            let yr = padded_range(
                gt.iter()
                    .map(|(_, v)| v[c])
                    .chain(est.iter().flat_map(|(_, e)| e.iter().map(move |(_, v)| v[c]))),
            );
            let mut chart = chart_builder(area, style, &format!("{sequence}: {}", names[c]))
                .build_cartesian_2d(tr.clone(), yr)?;
            draw_mesh(&mut chart, style, "time (s)", names[c])?;
            for (k, (name, e)) in est.iter().enumerate() {
                let color = method_color(k);
                chart
                    .draw_series(LineSeries::new(
                        e.iter().map(|(t, v)| (*t, v[c])),
                        color.stroke_width(1),
                    ))?
                    .label(*name)
                    .legend(legend_line(color));
            }
            if !gt.is_empty() {
                chart
                    .draw_series(LineSeries::new(
                        gt.iter().map(|(t, v)| (*t, v[c])),
                        BLACK.stroke_width(2),
                    ))?
                    .label("ground truth")
                    .legend(legend_line(BLACK));
            }
            if i == 0 {
                draw_legend(&mut chart, style)?;
            }
        }
        Ok(())
    })
}
