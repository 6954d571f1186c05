//! The window-length curve: median translation error against the clip length T, on a log axis
//! (drawn as log₁₀ T on a linear axis, tick labels written back as T).

use std::path::Path;

use plotters::prelude::*;

use super::{PlotStyle, chart_builder, draw_mesh, render};
use crate::{EvalError, WindowRow};

/// Plot median translation error against window length.
pub fn plot_window_study(path: &Path, rows: &[WindowRow], style: &PlotStyle) -> Result<(), EvalError> {
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            r.metrics
                .median_translation_m
                .map(|e| ((r.length as f64).log10(), e))
        })
        .collect();
    if pts.is_empty() {
        return Err(EvalError::Invalid(
            "window-length plot: no lengths with an error".into(),
        ));
    }
    let xmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let xmax = pts
        .iter()
        .map(|p| p.0)
        .fold(f64::NEG_INFINITY, f64::max)
        .max(xmin + 0.3);
    let ymax = pts.iter().map(|p| p.1).fold(0.0, f64::max) * 1.15;
    render(path, (800, 550), |root| {
        let mut chart = chart_builder(root, style, "Effect of window length")
            .build_cartesian_2d(xmin - 0.1..xmax + 0.1, 0.0..ymax.max(1e-3))?;
        if style.labels {
            chart
                .configure_mesh()
                .x_desc("window length T (frames, log scale)")
                .y_desc("median translation error (m)")
                .x_label_formatter(&|v| format!("{:.0}", 10f64.powf(*v)))
                .draw()?;
        } else {
            draw_mesh(&mut chart, style, "", "")?;
        }
        chart.draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))?;
        chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, BLUE.filled())))?;
        Ok(())
    })
}
