//! Distribution of the translation error per method: the cumulative distribution (share of
//! frames below each error) and a histogram drawn as outlines so that methods can overlap. Both
//! show the range that holds the bulk of the errors: the x axis ends at the 95th percentile of
//! all methods' errors pooled, and each legend entry states the share of that method's frames
//! beyond it (frames without an estimate included). Every other method is dashed, so two methods
//! with nearly the same curve (PoseNet and Bayesian PoseNet) both stay visible.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{Entry, Mark, draw_runs, with_legend_right};
use super::{DrawResult, Figure, PlotStyle, chart_builder, draw_mesh, method_color, render};
use crate::{EvalError, MethodResult};

/// The x axis of the distributions ends at this quantile of all methods' errors pooled.
pub const CLIP_QUANTILE: f64 = 0.95;

fn sorted_errors(m: &MethodResult) -> Vec<f64> {
    let mut e: Vec<f64> = m.errors().iter().map(|e| e.translation_m).collect();
    e.sort_by(f64::total_cmp);
    e
}

/// The end of the x axis: the [`CLIP_QUANTILE`] of every method's finite errors pooled (never 0).
pub fn clip_at(methods: &[MethodResult]) -> f64 {
    let mut all: Vec<f64> = methods
        .iter()
        .flat_map(sorted_errors)
        .filter(|e| e.is_finite())
        .collect();
    all.sort_by(f64::total_cmp);
    if all.is_empty() {
        return 1e-3;
    }
    let i = ((all.len() - 1) as f64 * CLIP_QUANTILE).round() as usize;
    all[i].max(1e-3)
}

/// The share of `m`'s frames (frames without an estimate included) whose error exceeds `x`.
fn share_beyond(m: &MethodResult, x: f64) -> f64 {
    let total = m.frames().count().max(1) as f64;
    let within = sorted_errors(m).iter().filter(|e| **e <= x).count() as f64;
    1.0 - within / total
}

/// Legend label of `m` on an axis ending at `x`: its name and the share of its frames beyond.
fn label(m: &MethodResult, x: f64) -> String {
    let share = 100.0 * share_beyond(m, x);
    let share = if share > 0.0 && share < 1.0 {
        format!("{share:.1}")
    } else {
        format!("{share:.0}")
    };
    format!("{} ({share} % beyond)", m.method)
}

/// The figure's title: what it shows and where its x axis ends.
fn title(what: &str, xmax: f64) -> String {
    format!(
        "{what}, x axis to the {:.0}th percentile ({xmax:.2} m)",
        100.0 * CLIP_QUANTILE
    )
}

/// The line style of the `k`-th method.
fn mark(k: usize) -> Mark {
    if k % 2 == 1 {
        Mark::Dashed(3)
    } else {
        Mark::Line(3)
    }
}

/// CDF of translation errors. Frames without estimate count as never reached, so a curve tops
/// out below 1 for a method that skipped frames.
pub fn plot_error_cdf(path: &Path, methods: &[MethodResult], style: &PlotStyle) -> Result<(), EvalError> {
    let xmax = clip_at(methods);
    let curves = methods
        .iter()
        .map(|m| {
            let e = sorted_errors(m);
            let total = m.frames().count().max(1) as f64;
            let mut pts = vec![(0.0, 0.0)];
            for (i, v) in e.iter().enumerate().take_while(|(_, v)| **v <= xmax) {
                pts.push((*v, i as f64 / total));
                pts.push((*v, (i + 1) as f64 / total));
            }
            let reached = e.iter().filter(|v| **v <= xmax).count() as f64 / total;
            pts.push((xmax, reached));
            (label(m, xmax), pts)
        })
        .collect();
    let title = title("Translation error CDF", xmax);
    render(
        path,
        &Curves {
            title,
            ranges: [xmax, 1.02],
            curves,
            style,
        },
    )
}

/// One line per method (in the method colours, with a legend beside the plot) over translation
/// error against fraction of frames: the frame both plots of this module draw into.
struct Curves<'a> {
    title: String,
    ranges: [f64; 2],
    curves: Vec<(String, Vec<(f64, f64)>)>,
    style: &'a PlotStyle,
}

impl Figure for Curves<'_> {
    fn size(&self) -> (u32, u32) {
        (900 + super::legend::strip_width(&self.entries(), self.style), 650)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let plot = with_legend_right(root, &self.entries(), self.style)?;
        let [xmax, ymax] = self.ranges;
        let mut chart =
            chart_builder(&plot, self.style, &self.title).build_cartesian_2d(0.0..xmax, 0.0..ymax)?;
        draw_mesh(
            &mut chart,
            self.style,
            "translation error (m)",
            "fraction of frames",
        )?;
        for (k, (_, pts)) in self.curves.iter().enumerate() {
            draw_runs(&mut chart, std::slice::from_ref(pts), method_color(k), mark(k))?;
        }
        Ok(())
    }
}

impl Curves<'_> {
    fn entries(&self) -> Vec<Entry> {
        self.curves
            .iter()
            .enumerate()
            .map(|(k, (name, _))| Entry::new(name.clone(), method_color(k), mark(k)))
            .collect()
    }
}

/// Bins of [`plot_error_histogram`].
pub const HISTOGRAM_BINS: usize = 30;

/// The histogram [`plot_error_histogram`] draws: the bin width (metres; bins start at 0 and end
/// at [`clip_at`]) and per method the fraction of its frames in each of the [`HISTOGRAM_BINS`]
/// bins (errors beyond the last bin are not counted: the legend states their share).
pub fn error_histogram(methods: &[MethodResult]) -> (f64, Vec<Vec<f64>>) {
    let xmax = clip_at(methods) * 1.0001;
    let width = xmax / HISTOGRAM_BINS as f64;
    let hists = methods
        .iter()
        .map(|m| {
            let mut h = vec![0.0; HISTOGRAM_BINS];
            let total = m.frames().count().max(1) as f64;
            for v in sorted_errors(m).into_iter().filter(|v| *v < xmax) {
                h[((v / width) as usize).min(HISTOGRAM_BINS - 1)] += 1.0 / total;
            }
            h
        })
        .collect();
    (width, hists)
}

/// Histogram of translation errors (30 bins up to [`clip_at`]), as fractions of frames.
pub fn plot_error_histogram(
    path: &Path,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let (width, hists) = error_histogram(methods);
    let xmax = width * HISTOGRAM_BINS as f64;
    let ymax = hists.iter().flatten().fold(0.0f64, |a, &b| a.max(b)).max(1e-3) * 1.1;
    let curves = methods
        .iter()
        .zip(&hists)
        .map(|(m, h)| {
            let mut pts = vec![(0.0, 0.0)];
            for (b, v) in h.iter().enumerate() {
                pts.push((b as f64 * width, *v));
                pts.push(((b + 1) as f64 * width, *v));
            }
            pts.push((xmax, 0.0));
            (label(m, xmax), pts)
        })
        .collect();
    let title = title("Translation error histogram", xmax);
    render(
        path,
        &Curves {
            title,
            ranges: [xmax, ymax],
            curves,
            style,
        },
    )
}
