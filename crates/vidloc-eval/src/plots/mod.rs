//! Figures, each written twice by the same drawing code: a PNG (plotters' bitmap backend) and an
//! SVG beside it (its vector backend), so a paper can take either. Every figure is a [`Figure`],
//! drawn on any plotters backend. Text needs a TrueType font, which is read at run time from the
//! usual system locations (or `$VIDLOC_FONT`); when none is found every figure is still drawn,
//! without captions, tick labels or legends — never a panic, never a missing file. Fonts are sized
//! for a figure printed at column width, legends sit beside the plotting area (never over the
//! data), and series are drawn as runs that break at jumps and angle wraps ([`series`]).
//! Each file is rendered to a temporary file beside its destination and renamed into place.

mod axes;
mod curves;
mod density;
mod errors;
mod legend;
pub mod series;
mod trajectory;
mod window;

pub use axes::{plot_estimated_axes, plot_pose_axes};
pub use curves::{CurvePoint, plot_training_curves};
pub use density::plot_density;
pub use errors::{HISTOGRAM_BINS, error_histogram, plot_error_cdf, plot_error_histogram};
pub(crate) use trajectory::{draw_top_view, floor_axes};
pub use trajectory::{equal_scale, plot_estimated_top_view, plot_top_view};
pub use window::{WindowReference, plot_window_study};

use std::error::Error;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::prelude::*;

use crate::{EvalError, MethodResult, SequenceResult};

/// Whether figures carry text (captions, tick labels, legends).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlotStyle {
    /// Draw text. Only set this when a font is registered ([`PlotStyle::detect`] does that).
    pub labels: bool,
}

/// Font files tried in order after `$VIDLOC_FONT` (Debian/Ubuntu `fonts-dejavu-core`, Fedora,
/// Arch, macOS).
const FONT_CANDIDATES: &[&str] = &[
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

impl PlotStyle {
    /// Register a system font for plotters (once per process) and label figures if that worked.
    pub fn detect() -> PlotStyle {
        static FOUND: OnceLock<bool> = OnceLock::new();
        let labels = *FOUND.get_or_init(|| {
            let env = std::env::var("VIDLOC_FONT").ok();
            env.iter()
                .map(String::as_str)
                .chain(FONT_CANDIDATES.iter().copied())
                .any(|p| {
                    let Ok(bytes) = std::fs::read(p) else { return false };
                    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
                })
        });
        PlotStyle { labels }
    }
}

pub(crate) type DrawResult = Result<(), Box<dyn Error>>;

/// Font sizes (pixels): figures are 800–1700 pixels wide, so these read at 7–9 pt when a figure
/// is printed one or two columns wide.
pub(crate) const CAPTION_FONT: u32 = 28;
/// Axis names.
pub(crate) const AXIS_FONT: u32 = 24;
/// Tick labels.
pub(crate) const TICK_FONT: u32 = 21;
/// Legend entries.
pub(crate) const LEGEND_FONT: u32 = 21;

/// A figure drawn on any plotters backend: the PNG and the SVG of [`render`] come from the same
/// [`Figure::draw`].
pub(crate) trait Figure {
    /// Size in pixels.
    fn size(&self) -> (u32, u32);
    /// Draw on `root` (already filled white).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// The SVG written beside a figure's PNG at `png`.
pub fn svg_path(png: &Path) -> std::path::PathBuf {
    png.with_extension("svg")
}

/// Render `figure` to the PNG `path` and the SVG beside it ([`svg_path`]), each atomically.
pub(crate) fn render(path: &Path, figure: &impl Figure) -> Result<(), EvalError> {
    let plot_error = |p: &Path, e: Box<dyn Error>| EvalError::Plot {
        path: p.to_path_buf(),
        message: e.to_string(),
    };
    vidloc_data::atomic::write_via_path(
        path,
        |tmp| {
            let drawn = (|| -> DrawResult {
                let root = BitMapBackend::new(tmp, figure.size()).into_drawing_area();
                root.fill(&WHITE)?;
                figure.draw(&root)?;
                root.present()?;
                Ok(())
            })();
            drawn.map_err(|e| plot_error(path, e))
        },
        |e| EvalError::io(path, e),
    )?;
    let svg = svg_path(path);
    let mut text = String::new();
    (|| -> DrawResult {
        let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root)?;
        root.present()?;
        Ok(())
    })()
    .map_err(|e| plot_error(&svg, e))?;
    crate::atomic::write_string_atomic(&svg, &text)
}

/// A chart on `area` with a caption and label areas when `style.labels`.
pub(crate) fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    style: &PlotStyle,
    caption: &str,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(10);
    if style.labels {
        if !caption.is_empty() {
            b.caption(caption, ("sans-serif", CAPTION_FONT));
        }
        b.x_label_area_size(56).y_label_area_size(86);
    } else {
        b.x_label_area_size(4).y_label_area_size(4);
    }
    b
}

/// Draw the grid, and tick labels and axis names when `style.labels`.
pub(crate) fn draw_mesh<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    style: &PlotStyle,
    x_desc: &str,
    y_desc: &str,
) -> DrawResult
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(RGBColor(235, 235, 235));
    if style.labels {
        mesh.x_desc(x_desc)
            .y_desc(y_desc)
            .x_labels(7)
            .y_labels(7)
            .label_style(("sans-serif", TICK_FONT))
            .axis_desc_style(("sans-serif", AXIS_FONT));
    } else {
        mesh.x_labels(0).y_labels(0);
    }
    mesh.draw()?;
    Ok(())
}

/// The colour of the `k`-th method (ground truth is black).
pub(crate) fn method_color(k: usize) -> RGBColor {
    const PALETTE: [RGBColor; 8] = [
        RGBColor(214, 39, 40),
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    PALETTE[k % PALETTE.len()]
}

/// A padded `[lo, hi]` range of `values` (never empty).
pub(crate) fn padded_range(values: impl IntoIterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let pad = ((hi - lo) * 0.05).max(1e-3);
    (lo - pad)..(hi + pad)
}

/// Sequence `sequence` of every method that has it, paired with its method; an error naming the
/// figure (`what`) when none has it.
fn sequence_of_each_method<'a>(
    methods: &'a [MethodResult],
    sequence: &str,
    what: &str,
) -> Result<Vec<(&'a MethodResult, &'a SequenceResult)>, EvalError> {
    let seqs: Vec<_> = methods
        .iter()
        .filter_map(|m| {
            m.sequences
                .iter()
                .find(|s| s.sequence == sequence)
                .map(|s| (m, s))
        })
        .collect();
    if seqs.is_empty() {
        return Err(EvalError::Invalid(format!(
            "{what}: no method has sequence {sequence}"
        )));
    }
    Ok(seqs)
}
