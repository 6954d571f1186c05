//! The paper's Stairs figure: the predicted density of one position coordinate along a sequence,
//! drawn as a heat map (time across, coordinate up; each column normalised to its peak so that
//! sharp and broad frames are both visible), with the ground-truth curve on top and a colour
//! bar beside it.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{Entry, Mark, draw_runs, with_legend_right};
use super::{DrawResult, Figure, LEGEND_FONT, PlotStyle, chart_builder, draw_mesh, padded_range, render};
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
    let tr = padded_range(frames.iter().map(|f| f.timestamp));
    let yr = padded_range(frames.iter().flat_map(|f| {
        std::iter::once(f.truth[axis]).chain(f.components.iter().flat_map(|c| {
            [
                c.mean[axis] - 2.0 * c.sigma[axis],
                c.mean[axis] + 2.0 * c.sigma[axis],
            ]
        }))
    }));
    render(
        path,
        &Density {
            frames,
            axis,
            tr,
            yr,
            style,
        },
    )
}

/// Bins of a frame's column.
const BINS: usize = 120;
/// Width of the colour bar and its labels, pixels.
const BAR: u32 = 150;

struct Density<'a> {
    frames: &'a [FrameMixture],
    axis: usize,
    tr: Range<f64>,
    yr: Range<f64>,
    style: &'a PlotStyle,
}

impl Figure for Density<'_> {
    fn size(&self) -> (u32, u32) {
        (1200, 560)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (frames, axis, style) = (self.frames, self.axis, self.style);
        let (tr, yr) = (self.tr.clone(), self.yr.clone());
        let dy = (yr.end - yr.start) / BINS as f64;
        let name = ["x", "y", "z"][axis];
        let (w, _) = root.dim_in_pixel();
        let (left, bar) = root.split_horizontally(w - BAR);
        let plot = with_legend_right(&left, &[Entry::new("ground truth", RED, Mark::Line(2))], style)?;
        let mut chart = chart_builder(
            &plot,
            style,
            &format!("{}: predicted density of {name}", frames[0].sequence),
        )
        .build_cartesian_2d(tr.clone(), yr.clone())?;
        // The mesh first: the heat map covers its grid lines, the axes and labels stay.
        draw_mesh(&mut chart, style, "time (s)", &format!("{name} (m)"))?;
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
        let truth: Vec<(f64, f64)> = frames.iter().map(|f| (f.timestamp, f.truth[axis])).collect();
        draw_runs(&mut chart, &[truth], RED, Mark::Line(2))?;
        draw_colour_bar(&bar, style)
    }
}

/// The colour bar: the viridis ramp from 0 (bottom) to 1 (top), "density / frame's peak".
fn draw_colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, style: &PlotStyle) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = (60i32, h as i32 - 70);
    let (x0, x1) = (10i32, 40i32);
    let steps = 100;
    for s in 0..steps {
        let v = s as f64 / (steps - 1) as f64;
        let y = bottom - ((bottom - top) as f64 * (s + 1) as f64 / steps as f64) as i32;
        let y_next = bottom - ((bottom - top) as f64 * s as f64 / steps as f64) as i32;
        area.draw(&Rectangle::new([(x0, y), (x1, y_next)], viridis(v).filled()))?;
    }
    area.draw(&Rectangle::new([(x0, top), (x1, bottom)], BLACK.stroke_width(1)))?;
    if style.labels {
        let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
        for (v, y) in [(1.0, top), (0.5, (top + bottom) / 2), (0.0, bottom)] {
            area.draw(&Text::new(
                format!("{v:.1}"),
                (x1 + 6, y - LEGEND_FONT as i32 / 2),
                font.clone(),
            ))?;
        }
        area.draw(&Text::new("density /", (x0 - 4, bottom + 12), font.clone()))?;
        area.draw(&Text::new(
            "frame peak",
            (x0 - 4, bottom + 12 + LEGEND_FONT as i32),
            font,
        ))?;
    }
    Ok(())
}
