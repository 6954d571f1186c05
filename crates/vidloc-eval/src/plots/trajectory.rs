//! Top view of a sequence: ground-truth camera path against each method's estimates, on the two
//! world axes along which the ground truth spreads most (the "floor plane" of that sequence),
//! drawn with equal scales on both axes (a 20 m × 2 m corridor is drawn long and thin).

use std::ops::Range;
use std::path::Path;

use plotters::prelude::*;

use super::{
    PlotStyle, chart_builder, draw_legend, draw_mesh, legend_line, method_color, padded_range, render,
    sequence_of_each_method,
};

/// Size of a top-view figure, pixels.
const SIZE: (u32, u32) = (800, 700);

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
/// [`chart_builder`] on a `size` figure: measured on a scratch bitmap, so that it is exactly what
/// the real figure gets.
fn plotting_pixels(size: (u32, u32), style: &PlotStyle, caption: &str) -> (u32, u32) {
    let mut scratch = vec![0u8; 3 * size.0 as usize * size.1 as usize];
    let root = BitMapBackend::with_buffer(&mut scratch, size).into_drawing_area();
    chart_builder(&root, style, caption)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)
        .map(|c| c.plotting_area().dim_in_pixel())
        .unwrap_or(size)
}

/// A labelled top view of `series` (name, colour, points) over the black ground truth `gt` (none
/// drawn when empty), on axes `(ax, ay)` with equal scales.
pub(crate) fn draw_top_view(
    path: &Path,
    caption: &str,
    axes: (usize, usize),
    gt: &[[f64; 3]],
    series: &[(String, RGBColor, Vec<[f64; 3]>)],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let (ax, ay) = axes;
    let names = ["x", "y", "z"];
    let all = || gt.iter().chain(series.iter().flat_map(|(_, _, p)| p.iter()));
    let (xr, yr) = equal_scale(
        padded_range(all().map(|p| p[ax])),
        padded_range(all().map(|p| p[ay])),
        plotting_pixels(SIZE, style, caption),
    );
    render(path, SIZE, |root| {
        let mut chart = chart_builder(root, style, caption).build_cartesian_2d(xr, yr)?;
        draw_mesh(
            &mut chart,
            style,
            &format!("{} (m)", names[ax]),
            &format!("{} (m)", names[ay]),
        )?;
        for (name, color, pts) in series {
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p[ax], p[ay])),
                    color.stroke_width(1),
                ))?
                .label(name.as_str())
                .legend(legend_line(*color));
        }
        if !gt.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    gt.iter().map(|p| (p[ax], p[ay])),
                    BLACK.stroke_width(2),
                ))?
                .label("ground truth")
                .legend(legend_line(BLACK));
        }
        draw_legend(&mut chart, style)?;
        Ok(())
    })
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
    let series: Vec<(String, RGBColor, Vec<[f64; 3]>)> = seqs
        .iter()
        .enumerate()
        .map(|(k, (m, s))| {
            let pts = s
                .frames
                .iter()
                .filter_map(|f| f.estimate.map(|e| e.position()))
                .collect();
            (m.method.clone(), method_color(k), pts)
        })
        .collect();
    draw_top_view(
        path,
        &format!("{sequence}: top view ({} vs {})", names[ay], names[ax]),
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
        &[(method.to_string(), method_color(0), pts)],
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
            let (w, h) = plotting_pixels(SIZE, &style, "caption");
            assert!(w > 600 && w < SIZE.0 && h > 500 && h < SIZE.1, "{w}×{h}");
        }
    }
}
