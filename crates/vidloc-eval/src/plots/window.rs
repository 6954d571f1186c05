//! The window-length curve: median translation error against the clip length T, on a log axis
//! (drawn as log₁₀ T on a linear axis) with a tick at every measured T, and a single-frame
//! method's median (PoseNet's) as a horizontal reference line: where the curve falls below it,
//! the temporal context pays.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{Entry, Mark, draw_runs, with_legend_right};
use super::{AXIS_FONT, DrawResult, Figure, PlotStyle, TICK_FONT, chart_builder, method_color, render};
use crate::{EvalError, WindowRow};

/// A reference error drawn across the window-length figure.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowReference {
    /// What it is, e.g. `PoseNet (RGB)`.
    pub method: String,
    /// Its median translation error over the same test frames.
    pub median_translation_m: f64,
}

/// Plot median translation error against window length, with `reference` as a dashed line.
pub fn plot_window_study(
    path: &Path,
    rows: &[WindowRow],
    reference: Option<&WindowReference>,
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let pts: Vec<(usize, f64)> = rows
        .iter()
        .filter_map(|r| r.metrics.median_translation_m.map(|e| (r.length, e)))
        .collect();
    if pts.is_empty() {
        return Err(EvalError::Invalid(
            "window-length plot: no lengths with an error".into(),
        ));
    }
    render(
        path,
        &WindowFigure {
            pts,
            reference,
            style,
        },
    )
}

struct WindowFigure<'a> {
    pts: Vec<(usize, f64)>,
    reference: Option<&'a WindowReference>,
    style: &'a PlotStyle,
}

impl WindowFigure<'_> {
    fn entries(&self) -> Vec<Entry> {
        let mut e = vec![Entry::new("VidLoc", method_color(1), Mark::Line(3))];
        if let Some(r) = self.reference {
            e.push(Entry::new(
                format!("{} ({:.2} m)", r.method, r.median_translation_m),
                method_color(2),
                Mark::Dashed(3),
            ));
        }
        e
    }
}

impl Figure for WindowFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900 + super::legend::strip_width(&self.entries(), self.style), 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let style = self.style;
        let log: Vec<(f64, f64)> = self.pts.iter().map(|&(t, e)| ((t as f64).log10(), e)).collect();
        let xmin = log.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let xmax = log
            .iter()
            .map(|p| p.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .max(xmin + 0.3);
        let reference = self.reference.map(|r| r.median_translation_m);
        let ymax = log
            .iter()
            .map(|p| p.1)
            .chain(reference)
            .fold(0.0, f64::max)
            .max(1e-3)
            * 1.15;
        let plot = with_legend_right(root, &self.entries(), style)?;
        let xr = (xmin - 0.1)..(xmax + 0.1);
        let mut chart = chart_builder(&plot, style, "Effect of window length")
            .build_cartesian_2d(xr.clone(), 0.0..ymax)?;
        // No automatic x ticks: one tick per measured T, drawn below.
        let mut mesh = chart.configure_mesh();
        mesh.disable_x_mesh()
            .x_labels(0)
            .light_line_style(RGBColor(235, 235, 235));
        if style.labels {
            mesh.x_desc("window length T (frames, log scale)")
                .y_desc("median translation error (m)")
                .y_labels(7)
                .label_style(("sans-serif", TICK_FONT))
                .axis_desc_style(("sans-serif", AXIS_FONT));
        } else {
            mesh.y_labels(0);
        }
        mesh.draw()?;
        for &(x, _) in &log {
            chart.draw_series(LineSeries::new([(x, 0.0), (x, ymax)], RGBColor(220, 220, 220)))?;
        }
        if style.labels {
            let font = ("sans-serif", TICK_FONT).into_font().color(&BLACK);
            for (&(t, _), &(x, _)) in self.pts.iter().zip(&log) {
                let (px, py) = chart.backend_coord(&(x, 0.0));
                let label = t.to_string();
                let half = (label.len() as i32 * TICK_FONT as i32 * 55 / 100) / 2;
                plot.draw(&Text::new(label, (px - half, py + 8), font.clone()))?;
            }
        }
        if let Some(r) = reference {
            draw_runs(
                &mut chart,
                &[vec![(xr.start, r), (xr.end, r)]],
                method_color(2),
                Mark::Dashed(3),
            )?;
        }
        draw_runs(
            &mut chart,
            std::slice::from_ref(&log),
            method_color(1),
            Mark::Line(3),
        )?;
        chart.draw_series(log.iter().map(|p| Circle::new(*p, 5, method_color(1).filled())))?;
        Ok(())
    }
}
