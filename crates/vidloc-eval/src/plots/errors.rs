//! Distribution of the translation error per method: the cumulative distribution (share of
//! frames below each error) and a histogram drawn as outlines so that methods can overlap.

use std::path::Path;

use plotters::prelude::*;

use super::{PlotStyle, chart_builder, draw_legend, draw_mesh, legend_line, method_color, render};
use crate::{EvalError, MethodResult};

fn sorted_errors(m: &MethodResult) -> Vec<f64> {
    let mut e: Vec<f64> = m.errors().iter().map(|e| e.translation_m).collect();
    e.sort_by(f64::total_cmp);
    e
}

fn max_error(methods: &[MethodResult]) -> f64 {
    methods
        .iter()
        .flat_map(sorted_errors)
        .fold(0.0, f64::max)
        .max(1e-3)
}

/// CDF of translation errors. Frames without estimate count as never reached, so a curve tops
/// out below 1 for a method that skipped frames.
pub fn plot_error_cdf(path: &Path, methods: &[MethodResult], style: &PlotStyle) -> Result<(), EvalError> {
    let xmax = max_error(methods) * 1.05;
    let curves = methods.iter().map(|m| {
        let e = sorted_errors(m);
        let total = m.frames().count().max(1) as f64;
        let mut pts = vec![(0.0, 0.0)];
        for (i, v) in e.iter().enumerate() {
            pts.push((*v, i as f64 / total));
            pts.push((*v, (i + 1) as f64 / total));
        }
        pts.push((xmax, e.len() as f64 / total));
        (m.method.as_str(), pts)
    });
    plot_curves(path, style, "Translation error CDF", [xmax, 1.02], curves)
}

/// One line per method (in the method colours, with a legend) over translation error against
/// fraction of frames: the frame both plots of this module draw into.
fn plot_curves<'a>(
    path: &Path,
    style: &PlotStyle,
    title: &str,
    [xmax, ymax]: [f64; 2],
    curves: impl Iterator<Item = (&'a str, Vec<(f64, f64)>)>,
) -> Result<(), EvalError> {
    render(path, (800, 600), |root| {
        let mut chart = chart_builder(root, style, title).build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
        draw_mesh(&mut chart, style, "translation error (m)", "fraction of frames")?;
        for (k, (name, pts)) in curves.enumerate() {
            let color = method_color(k);
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(2)))?
                .label(name)
                .legend(legend_line(color));
        }
        draw_legend(&mut chart, style)?;
        Ok(())
    })
}

/// Bins of [`plot_error_histogram`].
pub const HISTOGRAM_BINS: usize = 30;

/// The histogram [`plot_error_histogram`] draws: the bin width (metres; bins start at 0) and per
/// method the fraction of its frames in each of the [`HISTOGRAM_BINS`] bins.
pub fn error_histogram(methods: &[MethodResult]) -> (f64, Vec<Vec<f64>>) {
    let xmax = max_error(methods) * 1.0001;
    let width = xmax / HISTOGRAM_BINS as f64;
    let hists = methods
        .iter()
        .map(|m| {
            let mut h = vec![0.0; HISTOGRAM_BINS];
            let total = m.frames().count().max(1) as f64;
            for v in sorted_errors(m) {
                h[((v / width) as usize).min(HISTOGRAM_BINS - 1)] += 1.0 / total;
            }
            h
        })
        .collect();
    (width, hists)
}

/// Histogram of translation errors (30 bins over the common range), as fractions of frames.
pub fn plot_error_histogram(
    path: &Path,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let (width, hists) = error_histogram(methods);
    let xmax = width * HISTOGRAM_BINS as f64;
    let ymax = hists.iter().flatten().fold(0.0f64, |a, &b| a.max(b)).max(1e-3) * 1.1;
    let curves = methods.iter().zip(&hists).map(|(m, h)| {
        let mut pts = vec![(0.0, 0.0)];
        for (b, v) in h.iter().enumerate() {
            pts.push((b as f64 * width, *v));
            pts.push(((b + 1) as f64 * width, *v));
        }
        pts.push((xmax, 0.0));
        (m.method.as_str(), pts)
    });
    plot_curves(path, style, "Translation error histogram", [xmax, ymax], curves)
}
