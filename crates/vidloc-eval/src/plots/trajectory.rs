//! Top view of a sequence: ground-truth camera path against each method's estimates, on the two
//! world axes along which the ground truth spreads most (the "floor plane" of that sequence),
//! drawn with equal scales on both axes (a 20 m × 2 m corridor is drawn long and thin). Several
//! methods are drawn as small multiples — one panel per method over the ground truth, all on the
//! same axes — because six overlaid trajectories are a tangle; estimates are drawn as runs broken
//! where they jump off the path ([`super::series`]), so an outlier is a point, not a spike.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::legend::{Mark, draw_runs};
use super::series::{path_runs, position_jump};
use super::{
    CAPTION_FONT, DrawResult, Figure, PlotStyle, chart_builder, draw_mesh, method_color, padded_range,
    render, sequence_of_each_method,
};

/// One panel's series of a top view: its name, colour and per-frame position (`None`: a frame
/// without an estimate).
pub(crate) type PanelSeries = (String, RGBColor, Vec<Option<[f64; 3]>>);

/// Width of a top-view figure, pixels.
const WIDTH: u32 = 1200;
/// Height of the title strip above the panels, pixels.
const TITLE: u32 = 50;

/// `xr` and `yr` with the shorter one (in metres per pixel of a `px` plotting area) widened about
/// its centre, so that a metre is as long along x as along y.
pub fn equal_scale(xr: Range<f64>, yr: Range<f64>, px: (u32, u32)) -> (Range<f64>, Range<f64>) {
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let (sx, sy) = ((xr.end - xr.start) / w, (yr.end - yr.start) / h);
    let s = sx.max(sy);
    let widen = |r: Range<f64>, pixels: f64| {
        let (c, half) = ((r.start + r.end) / 2.0, s * pixels / 2.0);
        (c - half)..(c + half)
    };
    (widen(xr, w), widen(yr, h))
}

/// The plotting area (inside margins, caption and label areas) of a chart built by
/// [`chart_builder`] on a `size` area: measured on a scratch bitmap, so that it is exactly what
/// the real figure gets.
fn plotting_pixels(size: (u32, u32), style: &PlotStyle, caption: &str) -> (u32, u32) {
    let mut scratch = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    let root = BitMapBackend::with_buffer(&mut scratch, size).into_drawing_area();
    chart_builder(&root, style, caption)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map(|c| c.plotting_area().dim_in_pixel())
        .unwrap_or(size)
}

/// Panels across for `n` panels of data `aspect` (width over height) wide: one row for one or two
/// panels of flat data, two columns for long thin data, three otherwise.
fn columns(n: usize, aspect: f64) -> usize {
    match n {
        0 | 1 => 1,
        2 if aspect < 2.5 => 2,
        _ if aspect >= 2.5 => 2,
        _ => 3.min(n),
    }
}

/// Small multiples: one panel per series of `(name, colour, points)` (`None`: a frame without
/// an estimate), each over the black ground truth `gt` (none drawn when empty), on axes
/// `(ax, ay)` with equal scales and the same ranges in every panel; `title` above them.
pub(crate) fn draw_top_view(
    path: &Path,
    title: &str,
    axes: (usize, usize),
    gt: &[[f64; 3]],
    series: &[PanelSeries],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let (ax, ay) = axes;
    let all = || {
        gt.iter()
            .chain(series.iter().flat_map(|(_, _, p)| p.iter().flatten()))
    };
    let (xr, yr) = (
        padded_range(all().map(|p| p[ax])),
        padded_range(all().map(|p| p[ay])),
    );
    let aspect = (xr.end - xr.start) / (yr.end - yr.start);
    let cols = columns(series.len(), aspect);
    let rows = series.len().div_ceil(cols).max(1);
    let panel_w = WIDTH / cols as u32;
    // The panel's plotting area is as high as the data's aspect asks (within bounds), plus the
    // caption and the x label area.
    let probe = plotting_pixels((panel_w, 600), style, "caption");
    let chrome = (panel_w - probe.0, 600 - probe.1);
    let plot_h = ((probe.0 as f64 / aspect) as u32).clamp(160, 800);
    let panel_h = plot_h + chrome.1;
    let (xr, yr) = equal_scale(xr, yr, (probe.0, plot_h));
    let figure = TopView {
        size: (WIDTH, TITLE + rows as u32 * panel_h),
        title,
        axes,
        ranges: (xr, yr),
        cols,
        gt,
        series,
        // Without a ground truth there is no motion to judge a jump against: draw whole runs.
        jump: if gt.is_empty() {
            f64::INFINITY
        } else {
            position_jump(gt)
        },
        style,
    };
    render(path, &figure)
}

struct TopView<'a> {
    size: (u32, u32),
    title: &'a str,
    axes: (usize, usize),
    ranges: (Range<f64>, Range<f64>),
    cols: usize,
    gt: &'a [[f64; 3]],
    series: &'a [PanelSeries],
    jump: f64,
    style: &'a PlotStyle,
}

impl Figure for TopView<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (ax, ay) = self.axes;
        let names = ["x", "y", "z"];
        let style = self.style;
        let (top, body) = root.split_vertically(TITLE);
        if style.labels {
            top.titled(self.title, ("sans-serif", CAPTION_FONT))?;
        }
        let rows = self.series.len().div_ceil(self.cols).max(1);
        let panels = body.split_evenly((rows, self.cols));
        let planar = |pts: &[[f64; 3]]| pts.iter().map(|p| Some((p[ax], p[ay]))).collect::<Vec<_>>();
        let gt_runs = path_runs(&planar(self.gt), f64::INFINITY);
        for (area, (name, color, pts)) in panels.iter().zip(self.series) {
            let mut chart = chart_builder(area, style, name)
                .build_cartesian_2d(self.ranges.0.clone(), self.ranges.1.clone())?;
            draw_mesh(
                &mut chart,
                style,
                &format!("{} (m)", names[ax]),
                &format!("{} (m)", names[ay]),
            )?;
            // The truth first, the estimates over it: where they coincide, the estimate shows.
            draw_runs(&mut chart, &gt_runs, BLACK, Mark::Line(2))?;
            let est: Vec<Option<(f64, f64)>> = pts.iter().map(|p| p.map(|p| (p[ax], p[ay]))).collect();
            draw_runs(&mut chart, &path_runs(&est, self.jump), *color, Mark::Line(2))?;
        }
        Ok(())
    }
}

/// The two world axes (in index order) along which `gt` spreads most.
pub(crate) fn floor_axes(gt: &[[f64; 3]]) -> (usize, usize) {
    let spread = |a: usize| {
        let r = padded_range(gt.iter().map(|p| p[a]));
        r.end - r.start
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| spread(b).total_cmp(&spread(a)));
    (axes[0].min(axes[1]), axes[0].max(axes[1]))
}
use crate::{EvalError, MethodResult};

/// Plot sequence `sequence` of every method in `methods` (all over the same frames) from above.
pub fn plot_top_view(
    path: &Path,
    sequence: &str,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let seqs = sequence_of_each_method(methods, sequence, "top view")?;
    let gt: Vec<[f64; 3]> = seqs[0].1.frames.iter().map(|f| f.truth.position()).collect();
    let (ax, ay) = floor_axes(&gt);
    let names = ["x", "y", "z"];
    let series: Vec<PanelSeries> = seqs
        .iter()
        .enumerate()
        .map(|(k, (m, s))| {
            let pts = s
                .frames
                .iter()
                .map(|f| f.estimate.map(|e| e.position()))
                .collect();
            (m.method.clone(), method_color(k), pts)
        })
        .collect();
    draw_top_view(
        path,
        &format!(
            "{sequence}: top view ({} against {}), ground truth in black",
            names[ay], names[ax]
        ),
        (ax, ay),
        &gt,
        &series,
        style,
    )
}

/// Plot the estimated trajectory `poses` of one method from above, without ground truth (on the
/// two axes along which the estimates spread most).
pub fn plot_estimated_top_view(
    path: &Path,
    title: &str,
    method: &str,
    poses: &[vidloc_geometry::CamToWorld],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let pts: Vec<[f64; 3]> = poses.iter().map(|p| p.position()).collect();
    let (ax, ay) = floor_axes(&pts);
    let names = ["x", "y", "z"];
    draw_top_view(
        path,
        &format!("{title}: top view ({} vs {})", names[ay], names[ax]),
        (ax, ay),
        &[],
        &[(
            method.to_string(),
            method_color(0),
            pts.iter().copied().map(Some).collect(),
        )],
        style,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_scale_widens_the_short_axis_only() {
        // A 20 m × 2 m corridor in a 700 × 600 px area: 20/700 m/px along x, so y spans 600·20/700.
        let (x, y) = equal_scale(0.0..20.0, 4.0..6.0, (700, 600));
        assert_eq!(x, 0.0..20.0);
        let expect = 600.0 * 20.0 / 700.0;
        assert!(((y.end - y.start) - expect).abs() < 1e-9 && ((y.start + y.end) / 2.0 - 5.0).abs() < 1e-12);
        assert!((((x.end - x.start) / 700.0) - ((y.end - y.start) / 600.0)).abs() < 1e-12);
        // Tall data widen x instead.
        let (x, y) = equal_scale(0.0..1.0, 0.0..30.0, (700, 600));
        assert_eq!(y, 0.0..30.0);
        assert!(((x.end - x.start) - 35.0).abs() < 1e-9);
    }

    #[test]
    fn the_plotting_area_is_inside_the_figure() {
        // Labelled only where a font was found (as in every figure).
        for style in [PlotStyle { labels: false }, PlotStyle::detect()] {
            let (w, h) = plotting_pixels((800, 700), &style, "caption");
            assert!(w > 600 && w < 800 && h > 500 && h < 700, "{w}×{h}");
        }
    }

    #[test]
    fn long_thin_scenes_get_two_columns() {
        assert_eq!(columns(1, 5.0), 1);
        assert_eq!(columns(7, 8.0), 2);
        assert_eq!(columns(7, 1.4), 3);
        assert_eq!(columns(2, 1.0), 2);
    }
}
