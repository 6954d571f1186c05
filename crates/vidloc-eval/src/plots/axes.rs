//! The six pose coordinates against time — x, y, z (m) and roll, pitch, yaw (°) — ground truth
//! against each method, for one sequence (the layout of the paper's RobotCar figure). Angles are
//! wrapped to (−180°, 180°] and every series is drawn as runs that break at wraps, at jumps and at
//! frames without an estimate ([`super::series`]); the legend sits in a strip on the right.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{Entry, Mark, draw_runs, with_legend_right};
use super::series::{ANGLE_JUMP_DEG, angle_runs, position_jump, value_runs};
use super::{
    DrawResult, Figure, PlotStyle, chart_builder, draw_mesh, method_color, padded_range, render,
    sequence_of_each_method,
};
use crate::euler::roll_pitch_yaw_deg;
use crate::{EvalError, MethodResult, SequenceResult};
use vidloc_geometry::CamToWorld;

/// Per frame, its timestamp and `[x, y, z, roll, pitch, yaw]` (angles in (−180°, 180°]), or
/// `None` for a frame without an estimate.
type Coordinates = Vec<Option<(f64, [f64; 6])>>;

/// Per-frame coordinates of the estimates or the truth of `s`.
fn coordinates(s: &SequenceResult, truth: bool) -> Coordinates {
    s.frames
        .iter()
        .map(|f| {
            let pose = if truth { Some(f.truth) } else { f.estimate };
            pose.map(|p| (f.timestamp, pose_coordinates(&p)))
        })
        .collect()
}

/// `[x, y, z, roll, pitch, yaw]` of one pose.
fn pose_coordinates(p: &CamToWorld) -> [f64; 6] {
    let x = p.position();
    let [r, pi, y] = roll_pitch_yaw_deg(p.orientation());
    [x[0], x[1], x[2], r, pi, y]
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
    render(
        path,
        &Axes {
            sequence,
            gt: &gt,
            est: &est,
            style,
        },
    )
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
    let est: Coordinates = poses
        .iter()
        .map(|(t, p)| Some((*t, pose_coordinates(p))))
        .collect();
    render(
        path,
        &Axes {
            sequence: title,
            gt: &[],
            est: &[(method, est)],
            style,
        },
    )
}

/// The six panels: every series of `est` (name, coordinates) over the black ground truth `gt`
/// (none drawn when empty).
struct Axes<'a> {
    sequence: &'a str,
    gt: &'a [Option<(f64, [f64; 6])>],
    est: &'a [(&'a str, Coordinates)],
    style: &'a PlotStyle,
}

impl Figure for Axes<'_> {
    fn size(&self) -> (u32, u32) {
        (1400, 1150)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (gt, est, style) = (self.gt, self.est, self.style);
        let flat = |c: &Coordinates| c.iter().flatten().copied().collect::<Vec<_>>();
        let gt_flat = flat(&gt.to_vec());
        let est_flat: Vec<Vec<(f64, [f64; 6])>> = est.iter().map(|(_, e)| flat(e)).collect();
        let times = gt_flat.iter().chain(est_flat.iter().flatten()).map(|(t, _)| *t);
        let tr = padded_range(times);
        // Jumps are judged against the ground truth's own motion (or, without one, the estimates').
        let reference: Vec<[f64; 3]> = if gt_flat.is_empty() {
            &est_flat[0]
        } else {
            &gt_flat
        }
        .iter()
        .map(|(_, v)| [v[0], v[1], v[2]])
        .collect();
        let pos_jump = position_jump(&reference);
        let mut entries: Vec<Entry> = est
            .iter()
            .enumerate()
            .map(|(k, (name, _))| Entry::new(*name, method_color(k), Mark::Line(2)))
            .collect();
        if !gt.is_empty() {
            entries.push(Entry::new("ground truth", BLACK, Mark::Line(3)));
        }
        let plot = with_legend_right(root, &entries, style)?;
        let names = ["x (m)", "y (m)", "z (m)", "roll (°)", "pitch (°)", "yaw (°)"];
        let panels = plot.split_evenly((3, 2));
        // Column-major: left column positions, right column angles.
        for (i, area) in panels.iter().enumerate() {
            let c = (i % 2) * 3 + i / 2;
            let angle = c >= 3;
            let series_runs = |s: &Coordinates| {
                let pts: Vec<Option<(f64, f64)>> = s.iter().map(|p| p.map(|(t, v)| (t, v[c]))).collect();
                if angle {
                    angle_runs(&pts, ANGLE_JUMP_DEG)
                } else {
                    value_runs(&pts, pos_jump)
                }
            };
            let yr = if angle {
                -180.0..180.0
            } else {
                padded_range(gt_flat.iter().chain(est_flat.iter().flatten()).map(|(_, v)| v[c]))
            };
            let mut chart = chart_builder(area, style, &format!("{}: {}", self.sequence, names[c]))
                .build_cartesian_2d(tr.clone(), yr)?;
            draw_mesh(&mut chart, style, "time (s)", names[c])?;
            for (k, (_, e)) in est.iter().enumerate() {
                draw_runs(&mut chart, &series_runs(e), method_color(k), Mark::Line(1))?;
            }
            if !gt.is_empty() {
                draw_runs(&mut chart, &series_runs(&gt.to_vec()), BLACK, Mark::Line(2))?;
            }
        }
        Ok(())
    }
}
