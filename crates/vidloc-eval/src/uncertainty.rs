//! Calibration of the mixture-density output (the paper's uncertainty experiment): is the
//! predicted spread honest? For each frame the model gives a mixture of axis-aligned Gaussians
//! over the camera position; we report
//!
//! * the mean negative log-likelihood of the ground-truth position under the mixture (nats);
//! * per-axis coverage: the share of frames whose ground truth lies within 1σ / 2σ of the
//!   **top component** (largest weight) on that axis — 68.27 % / 95.45 % if calibrated;
//! * ball coverage: the share within the top component's Mahalanobis ball holding 68.27 % /
//!   95.45 % of its mass in 3-D (d² ≤ 3.527 / 8.025, the χ²₃ quantiles).
//!
//! Per-frame parameters are saved as JSON and CSV so the density figure can be redrawn elsewhere.

use std::path::Path;

use vidloc_data::LengthUnit;

use crate::EvalError;
use crate::atomic::write_string_atomic;
use crate::csv_file::write_csv;

/// Probability mass within ±1σ of a 1-D Gaussian: erf(1/√2).
pub const ONE_SIGMA: f64 = 0.6826894921370859;
/// Probability mass within ±2σ of a 1-D Gaussian: erf(2/√2).
pub const TWO_SIGMA: f64 = 0.9544997361036416;
/// χ²₃ quantile at [`ONE_SIGMA`] (scipy.stats.chi2.ppf(0.6826894921370859, 3)).
pub const CHI2_3_ONE_SIGMA: f64 = 3.5267403802617303;
/// χ²₃ quantile at [`TWO_SIGMA`] (scipy.stats.chi2.ppf(0.9544997361036416, 3)).
pub const CHI2_3_TWO_SIGMA: f64 = 8.024881760266252;

/// One Gaussian of a position mixture.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MixtureComponent {
    /// Mixing weight (weights of a frame sum to 1).
    pub weight: f64,
    /// Mean position, metres.
    pub mean: [f64; 3],
    /// Standard deviation per axis, metres (> 0).
    pub sigma: [f64; 3],
}

/// The predicted position density of one frame, with its ground truth.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FrameMixture {
    /// Sequence name.
    pub sequence: String,
    /// Frame number within the sequence.
    pub index: usize,
    /// Seconds since the sequence start.
    pub timestamp: f64,
    /// Ground-truth camera position, metres.
    pub truth: [f64; 3],
    /// Mixture components.
    pub components: Vec<MixtureComponent>,
}

impl FrameMixture {
    /// The component with the largest weight.
    pub fn top(&self) -> Option<&MixtureComponent> {
        self.components
            .iter()
            .max_by(|a, b| a.weight.total_cmp(&b.weight))
    }
}

fn log_normal_1d(x: f64, mu: f64, sigma: f64) -> f64 {
    let z = (x - mu) / sigma;
    -0.5 * z * z - sigma.ln() - 0.5 * (2.0 * std::f64::consts::PI).ln()
}

fn log_sum_exp(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return m;
    }
    m + v.iter().map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// `log p(x)` of a 3-D position under the mixture.
pub fn log_density(components: &[MixtureComponent], x: [f64; 3]) -> f64 {
    log_sum_exp(components.iter().map(|c| {
        c.weight.ln()
            + (0..3)
                .map(|a| log_normal_1d(x[a], c.mean[a], c.sigma[a]))
                .sum::<f64>()
    }))
}

/// Marginal density of coordinate `axis` at `x` under the mixture.
pub fn marginal_density(components: &[MixtureComponent], axis: usize, x: f64) -> f64 {
    components
        .iter()
        .map(|c| c.weight * log_normal_1d(x, c.mean[axis], c.sigma[axis]).exp())
        .sum()
}

/// The calibration numbers of a set of frames.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Calibration {
    /// Frames evaluated.
    pub frames: usize,
    /// Mean −log p(ground-truth position), nats.
    pub mean_nll_nats: f64,
    /// Percentage of frames within 1σ of the top component, per axis (68.27 if calibrated).
    pub axis_within_1sigma_pct: [f64; 3],
    /// Percentage within 2σ per axis (95.45 if calibrated).
    pub axis_within_2sigma_pct: [f64; 3],
    /// Percentage inside the top component's 68.27 % Mahalanobis ball (d² ≤ 3.527).
    pub ball_within_1sigma_pct: f64,
    /// Percentage inside the 95.45 % ball (d² ≤ 8.025).
    pub ball_within_2sigma_pct: f64,
    /// Median σ of the top component per axis, metres.
    pub median_top_sigma_m: [f64; 3],
}

/// Calibration of `frames`' mixtures against their ground truth.
pub fn calibration(frames: &[FrameMixture]) -> Result<Calibration, EvalError> {
    let used: Vec<(&FrameMixture, &MixtureComponent)> =
        frames.iter().filter_map(|f| f.top().map(|t| (f, t))).collect();
    if used.is_empty() {
        return Err(EvalError::Invalid(
            "calibration: no frames with mixture components".into(),
        ));
    }
    for (f, _) in &used {
        if f.components
            .iter()
            .any(|c| c.weight.is_nan() || c.weight <= 0.0 || c.sigma.iter().any(|s| s.is_nan() || *s <= 0.0))
        {
            return Err(EvalError::Invalid(format!(
                "calibration: {} frame {} has a non-positive weight or σ",
                f.sequence, f.index
            )));
        }
    }
    let n = used.len() as f64;
    let pct = |count: usize| 100.0 * count as f64 / n;
    let z = |f: &FrameMixture, c: &MixtureComponent, a: usize| ((f.truth[a] - c.mean[a]) / c.sigma[a]).abs();
    let axis = |k: f64| -> [f64; 3] {
        std::array::from_fn(|a| pct(used.iter().filter(|(f, c)| z(f, c, a) <= k).count()))
    };
    let d2 = |f: &FrameMixture, c: &MixtureComponent| (0..3).map(|a| z(f, c, a).powi(2)).sum::<f64>();
    let nll = -used
        .iter()
        .map(|(f, _)| log_density(&f.components, f.truth))
        .sum::<f64>()
        / n;
    let median_top_sigma_m = std::array::from_fn(|a| {
        vidloc_geometry::median(&used.iter().map(|(_, c)| c.sigma[a]).collect::<Vec<_>>())
    });
    Ok(Calibration {
        frames: used.len(),
        mean_nll_nats: nll,
        axis_within_1sigma_pct: axis(1.0),
        axis_within_2sigma_pct: axis(2.0),
        ball_within_1sigma_pct: pct(used.iter().filter(|(f, c)| d2(f, c) <= CHI2_3_ONE_SIGMA).count()),
        ball_within_2sigma_pct: pct(used.iter().filter(|(f, c)| d2(f, c) <= CHI2_3_TWO_SIGMA).count()),
        median_top_sigma_m,
    })
}

/// The factor on every σ that puts 68.27 % of `frames` inside their top component's 68.27 %
/// Mahalanobis ball: scaling σ by `s` divides each squared distance d² by s², so
/// `s = √(q / 3.527)` with `q` the 68.27 % quantile of the frames' d² (a one-parameter post-hoc
/// recalibration, like temperature scaling of a classifier). Fit it on held-out training frames,
/// never on the test split, and apply it with [`scale_sigmas`].
pub fn fit_sigma_scale(frames: &[FrameMixture]) -> Result<f64, EvalError> {
    let mut d2: Vec<f64> = frames
        .iter()
        .filter_map(|f| {
            f.top().map(|c| {
                (0..3)
                    .map(|a| ((f.truth[a] - c.mean[a]) / c.sigma[a]).powi(2))
                    .sum::<f64>()
            })
        })
        .collect();
    if d2.is_empty() || d2.iter().any(|v| !v.is_finite()) {
        return Err(EvalError::Invalid(
            "σ scale: no frames with finite mixture components".into(),
        ));
    }
    d2.sort_by(f64::total_cmp);
    // Smallest d² that at least 68.27 % of the frames do not exceed.
    let k = ((ONE_SIGMA * d2.len() as f64).ceil() as usize).clamp(1, d2.len()) - 1;
    let scale = (d2[k] / CHI2_3_ONE_SIGMA).sqrt();
    if scale > 0.0 {
        Ok(scale)
    } else {
        Err(EvalError::Invalid(
            "σ scale: the ground truth sits on the mixture means, nothing to fit".into(),
        ))
    }
}

/// `frames` with every component's σ multiplied by `scale` (means and weights unchanged).
pub fn scale_sigmas(frames: &[FrameMixture], scale: f64) -> Vec<FrameMixture> {
    frames
        .iter()
        .map(|f| FrameMixture {
            components: f
                .components
                .iter()
                .map(|c| MixtureComponent {
                    sigma: c.sigma.map(|s| s * scale),
                    ..*c
                })
                .collect(),
            ..f.clone()
        })
        .collect()
}

/// The calibration as a Markdown table, with what a calibrated model would give.
pub fn calibration_markdown(c: &Calibration) -> String {
    calibration_markdown_in(c, LengthUnit::Metres)
}

/// [`calibration_markdown`] with the σ of positions in `unit` (`m`, or `units` unscaled).
pub fn calibration_markdown_in(c: &Calibration, unit: LengthUnit) -> String {
    let ax = |v: [f64; 3]| format!("{:.1} / {:.1} / {:.1} %", v[0], v[1], v[2]);
    format!(
        "| Measure (top component unless stated) | Observed | Calibrated |\n|---|---:|---:|\n\
         | Frames | {} | |\n\
         | Mean NLL of ground-truth position (full mixture) | {:.3} nats | |\n\
         | Within 1σ, per axis x / y / z | {} | 68.3 % |\n\
         | Within 2σ, per axis x / y / z | {} | 95.4 % |\n\
         | Inside 68.3 % Mahalanobis ball (3-D) | {:.1} % | 68.3 % |\n\
         | Inside 95.4 % Mahalanobis ball (3-D) | {:.1} % | 95.4 % |\n\
         | Median σ x / y / z | {:.3} / {:.3} / {:.3} {} | |\n",
        c.frames,
        c.mean_nll_nats,
        ax(c.axis_within_1sigma_pct),
        ax(c.axis_within_2sigma_pct),
        c.ball_within_1sigma_pct,
        c.ball_within_2sigma_pct,
        c.median_top_sigma_m[0],
        c.median_top_sigma_m[1],
        c.median_top_sigma_m[2],
        unit.symbol(),
    )
}

/// Save per-frame mixtures as JSON (an array of [`FrameMixture`]).
pub fn write_mixtures_json(path: &Path, frames: &[FrameMixture]) -> Result<(), EvalError> {
    let text = serde_json::to_string_pretty(frames).map_err(|source| EvalError::Json {
        path: path.to_path_buf(),
        source,
    })?;
    write_string_atomic(path, &(text + "\n"))
}

/// Save per-frame mixtures as CSV, one row per component:
/// `sequence,frame,timestamp,component,weight,mean_x,mean_y,mean_z,sigma_x,sigma_y,sigma_z,truth_x,truth_y,truth_z`.
pub fn write_mixtures_csv(path: &Path, frames: &[FrameMixture]) -> Result<(), EvalError> {
    let header = [
        "sequence",
        "frame",
        "timestamp",
        "component",
        "weight",
        "mean_x",
        "mean_y",
        "mean_z",
        "sigma_x",
        "sigma_y",
        "sigma_z",
        "truth_x",
        "truth_y",
        "truth_z",
    ];
    let rows = frames.iter().flat_map(|f| {
        f.components.iter().enumerate().map(move |(k, c)| {
            let mut row = vec![
                f.sequence.clone(),
                f.index.to_string(),
                format!("{:.6}", f.timestamp),
                k.to_string(),
            ];
            let values = [c.weight].into_iter().chain(c.mean).chain(c.sigma).chain(f.truth);
            row.extend(values.map(|v| format!("{v:.6}")));
            row
        })
    });
    write_csv(path, &header, rows)
}
