//! A training run's curves (`curves.png` in its run directory): training loss and validation
//! medians against Adam steps, so a user sees at a glance whether a run under- or over-trained —
//! a validation error still falling at the end asks for more steps, one rising again for fewer
//! (or `train.checkpoint = "best"`, which keeps the lowest).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{DrawResult, Figure, PlotStyle, chart_builder, draw_mesh, method_color, padded_range, render};
use crate::EvalError;

/// One epoch's point of the curves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurvePoint {
    /// Adam steps from the start of the run to the end of the epoch.
    pub step: f64,
    /// Mean training loss of the epoch.
    pub train_loss: f64,
    /// Validation median translation error (metres, or the dataset's unit), if validated.
    pub val_translation: Option<f64>,
    /// Validation median rotation error, degrees, if validated.
    pub val_rotation_deg: Option<f64>,
}

/// Draws three panels stacked — training loss, validation median translation, validation median
/// rotation — against steps. Panels without values (no validation) say so in their caption.
pub fn plot_training_curves(path: &Path, points: &[CurvePoint], style: &PlotStyle) -> Result<(), EvalError> {
    render(path, &Curves { points, style })
}

struct Curves<'a> {
    points: &'a [CurvePoint],
    style: &'a PlotStyle,
}

impl Figure for Curves<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 1050)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let (points, style) = (self.points, self.style);
        let xmax = points.iter().map(|p| p.step).fold(1.0, f64::max);
        type Get = fn(&CurvePoint) -> Option<f64>;
        let panels: [(&str, &str, Get); 3] = [
            ("training loss", "loss", |p| Some(p.train_loss)),
            ("validation median translation", "translation error", |p| {
                p.val_translation
            }),
            ("validation median rotation", "rotation error (°)", |p| {
                p.val_rotation_deg
            }),
        ];
        for (k, (area, (title, y_desc, get))) in root.split_evenly((3, 1)).iter().zip(panels).enumerate() {
            let series: Vec<(f64, f64)> = points
                .iter()
                .filter_map(|p| get(p).filter(|v| v.is_finite()).map(|v| (p.step, v)))
                .collect();
            let caption = if series.is_empty() {
                format!("{title}: none (no validation frames)")
            } else {
                title.to_string()
            };
            let y = padded_range(series.iter().map(|&(_, v)| v).chain([0.0]));
            let mut chart = chart_builder(area, style, &caption).build_cartesian_2d(0.0..xmax, y)?;
            draw_mesh(&mut chart, style, "Adam steps", y_desc)?;
            let color = method_color(k);
            chart.draw_series(LineSeries::new(series.iter().copied(), color.stroke_width(2)))?;
            chart.draw_series(series.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
        }
        Ok(())
    }
}
