//! Top view of a sequence: ground-truth camera path against each method's estimates, on the two
//! world axes along which the ground truth spreads most (the "floor plane" of that sequence).

use std::path::Path;

use plotters::prelude::*;

use super::{
    PlotStyle, chart_builder, draw_legend, draw_mesh, legend_line, method_color, padded_range, render,
    sequence_of_each_method,
};
use crate::{EvalError, MethodResult};

/// Plot sequence `sequence` of every method in `methods` (all over the same frames) from above.
pub fn plot_top_view(
    path: &Path,
    sequence: &str,
    methods: &[MethodResult],
    style: &PlotStyle,
) -> Result<(), EvalError> {
    let seqs = sequence_of_each_method(methods, sequence, "top view")?;
    let first = seqs[0].1;
    let gt: Vec<[f64; 3]> = first.frames.iter().map(|f| f.truth.position()).collect();
    let spread = |a: usize| {
        let r = padded_range(gt.iter().map(|p| p[a]));
        r.end - r.start
    };
    let mut axes = [0usize, 1, 2];
    axes.sort_by(|&a, &b| spread(b).total_cmp(&spread(a)));
    let (ax, ay) = (axes[0].min(axes[1]), axes[0].max(axes[1]));
    let names = ["x", "y", "z"];
    let all_points = seqs
        .iter()
        .flat_map(|(_, s)| s.frames.iter().filter_map(|f| f.estimate.map(|e| e.position())))
        .chain(gt.iter().copied())
        .collect::<Vec<_>>();
    let xr = padded_range(all_points.iter().map(|p| p[ax]));
    let yr = padded_range(all_points.iter().map(|p| p[ay]));
    render(path, (800, 700), |root| {
        let mut chart = chart_builder(
            root,
            style,
            &format!("{sequence}: top view ({} vs {})", names[ay], names[ax]),
        )
        .build_cartesian_2d(xr, yr)?;
        draw_mesh(
            &mut chart,
            style,
            &format!("{} (m)", names[ax]),
            &format!("{} (m)", names[ay]),
        )?;
        for (k, (m, s)) in seqs.iter().enumerate() {
            let color = method_color(k);
            let pts: Vec<(f64, f64)> = s
                .frames
                .iter()
                .filter_map(|f| f.estimate.map(|e| (e.position()[ax], e.position()[ay])))
                .collect();
            chart
                .draw_series(LineSeries::new(pts, color.stroke_width(1)))?
                .label(m.method.as_str())
                .legend(legend_line(color));
        }
        chart
            .draw_series(LineSeries::new(
                gt.iter().map(|p| (p[ax], p[ay])),
                BLACK.stroke_width(2),
            ))?
            .label("ground truth")
            .legend(legend_line(BLACK));
        draw_legend(&mut chart, style)?;
        Ok(())
    })
}
