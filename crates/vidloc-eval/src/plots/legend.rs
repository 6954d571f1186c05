//! Legends drawn in their own strip beside the plotting area, so that they never cover data, and
//! the series styles they explain (solid or dashed lines; a run of one point is a dot).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, LEGEND_FONT, PlotStyle};

/// How a series is drawn, and so its legend mark.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Mark {
    /// A solid line of this width.
    Line(u32),
    /// A dashed line of this width.
    Dashed(u32),
}

/// One legend entry.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Entry {
    pub label: String,
    pub color: RGBColor,
    pub mark: Mark,
}

impl Entry {
    pub(crate) fn new(label: impl Into<String>, color: RGBColor, mark: Mark) -> Entry {
        Entry {
            label: label.into(),
            color,
            mark,
        }
    }
}

/// Width in pixels of a legend strip that fits `entries` (an estimate from the longest label).
pub(crate) fn strip_width(entries: &[Entry], style: &PlotStyle) -> u32 {
    if !style.labels || entries.is_empty() {
        return 0;
    }
    let chars = entries.iter().map(|e| e.label.chars().count()).max().unwrap_or(0) as u32;
    70 + chars * LEGEND_FONT * 47 / 100
}

/// Split `root` into the plotting part and a legend strip on its right that fits `entries`, and
/// draw the legend there; returns the plotting part.
pub(crate) fn with_legend_right<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[Entry],
    style: &PlotStyle,
) -> Result<DrawingArea<DB, Shift>, Box<dyn std::error::Error>>
where
    DB::ErrorType: 'static,
{
    let width = strip_width(entries, style);
    if width == 0 {
        return Ok(root.clone());
    }
    let (w, _) = root.dim_in_pixel();
    let (plot, strip) = root.split_horizontally(w.saturating_sub(width));
    draw_entries(&strip, entries, 60)?;
    Ok(plot)
}

/// The entries one below the other from `top` pixels down, each a mark then its label.
fn draw_entries<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, entries: &[Entry], top: i32) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let step = LEGEND_FONT as i32 * 3 / 2;
    let font = ("sans-serif", LEGEND_FONT).into_font().color(&BLACK);
    for (i, e) in entries.iter().enumerate() {
        let y = top + i as i32 * step;
        let (x0, x1) = (8, 44);
        match e.mark {
            Mark::Line(w) => {
                area.draw(&PathElement::new(
                    vec![(x0, y), (x1, y)],
                    e.color.stroke_width(w.max(2)),
                ))?;
            }
            Mark::Dashed(w) => {
                for k in 0..3 {
                    let a = x0 + k * 13;
                    area.draw(&PathElement::new(
                        vec![(a, y), (a + 8, y)],
                        e.color.stroke_width(w.max(2)),
                    ))?;
                }
            }
        }
        area.draw(&Text::new(
            e.label.clone(),
            (x1 + 10, y - LEGEND_FONT as i32 / 2),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// Draw the runs of one series on `chart`: runs of two or more points as lines (dashed for
/// [`Mark::Dashed`]), single points as dots.
pub(crate) fn draw_runs<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    runs: &[Vec<(f64, f64)>],
    color: RGBColor,
    mark: Mark,
) -> DrawResult
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    for run in runs {
        match mark {
            _ if run.len() == 1 => {
                chart.draw_series(run.iter().map(|p| Circle::new(*p, 2, color.filled())))?;
            }
            Mark::Line(1) => {
                chart.draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(1)))?;
            }
            // A wide polyline is drawn segment by segment: plotters joins wide segments with
            // mitres, and a jittery series that turns back on itself gets mitre spikes far
            // beyond its points.
            Mark::Line(w) => {
                chart.draw_series(
                    run.windows(2)
                        .map(|s| PathElement::new(vec![s[0], s[1]], color.stroke_width(w))),
                )?;
            }
            Mark::Dashed(w) => {
                chart.draw_series(DashedLineSeries::new(
                    run.iter().copied(),
                    9,
                    6,
                    color.stroke_width(w),
                ))?;
            }
        }
    }
    Ok(())
}
