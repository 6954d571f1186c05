//! The paper's Stairs figure: the predicted density of one position coordinate along a sequence,
//! drawn as a heat map (time across, coordinate up; each column normalised to its peak so that
//! sharp and broad frames are both visible), with the ground-truth curve on top.

use std::path::Path;

use plotters::prelude::*;

use super::{PlotStyle, chart_builder, draw_legend, draw_mesh, legend_line, padded_range, render};
use crate::EvalError;
use crate::uncertainty::{FrameMixture, marginal_density};

/// A perceptually ordered colour for `v` in [0, 1] (viridis, piecewise linear).
fn viridis(v: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 5] = [
        (68, 1, 84),
        (59, 82, 139),
        (33, 145, 140),
        (94, 201, 98),
        (253, 231, 37),
    ];
    let v = v.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (v.floor() as usize).min(STOPS.len() - 2);
    let f = v - i as f64;
    let lerp = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// Heat map of the mixture density of coordinate `axis` (0 = x, 1 = y, 2 = z) over the frames
/// of one sequence (in time order), with the ground truth drawn over it.
pub fn plot_density(
    path: &Path,
    frames: &[FrameMixture],
    axis: usize,
    style: &PlotStyle,
) -> Result<(), EvalError> {
    if frames.is_empty() || axis > 2 {
        return Err(EvalError::Invalid(
            "density plot: needs frames and an axis 0, 1 or 2".into(),
        ));
    }
    const BINS: usize = 120;
    let tr = padded_range(frames.iter().map(|f| f.timestamp));
    let yr = padded_range(frames.iter().flat_map(|f| {
        std::iter::once(f.truth[axis]).chain(f.components.iter().flat_map(|c| {
            [
                c.mean[axis] - 2.0 * c.sigma[axis],
                c.mean[axis] + 2.0 * c.sigma[axis],
            ]
        }))
    }));
    let dy = (yr.end - yr.start) / BINS as f64;
    let name = ["x", "y", "z"][axis];
    render(path, (1000, 500), |root| {
        let mut chart = chart_builder(
            root,
            style,
            &format!("{}: predicted density of {name}", frames[0].sequence),
        )
        .build_cartesian_2d(tr.clone(), yr.clone())?;
        for (i, f) in frames.iter().enumerate() {
            let t0 = if i == 0 {
                tr.start
            } else {
                0.5 * (frames[i - 1].timestamp + f.timestamp)
            };
            let t1 = if i + 1 == frames.len() {
                tr.end
            } else {
                0.5 * (f.timestamp + frames[i + 1].timestamp)
            };
            let col: Vec<f64> = (0..BINS)
                .map(|b| marginal_density(&f.components, axis, yr.start + (b as f64 + 0.5) * dy))
                .collect();
            let peak = col.iter().copied().fold(0.0f64, f64::max);
            chart.draw_series(col.iter().enumerate().map(|(b, d)| {
                let y0 = yr.start + b as f64 * dy;
                let v = if peak > 0.0 { d / peak } else { 0.0 };
                Rectangle::new([(t0, y0), (t1, y0 + dy)], viridis(v).filled())
            }))?;
        }
        draw_mesh(&mut chart, style, "time (s)", &format!("{name} (m)"))?;
        chart
            .draw_series(LineSeries::new(
                frames.iter().map(|f| (f.timestamp, f.truth[axis])),
                RED.stroke_width(2),
            ))?
            .label("ground truth")
            .legend(legend_line(RED));
        draw_legend(&mut chart, style)?;
        Ok(())
    })
}
