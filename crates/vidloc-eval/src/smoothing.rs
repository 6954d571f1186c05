//! The smoothing baseline of Kroeger & Van Gool (2014) as used by the VidLoc paper: fit cubic
//! smoothing splines over time to a per-frame method's estimates within each test sequence and
//! read the smoothed pose back at every frame.
//!
//! Translation is smoothed per axis. Rotation respects the double cover `q ≡ −q`: the signs of
//! the quaternions are made consistent along the sequence (each one on the hemisphere of its
//! predecessor), the four components are smoothed and the result is re-normalised.
//!
//! The smoothing strength λ is a hyper-parameter and must be chosen without the test split:
//! [`select_lambdas`] picks, from a grid, the λ minimising the median error on sequences the
//! caller provides (training or validation predictions against their ground truth).

use vidloc_geometry::{CamToWorld, Pose, Quat, median};

use crate::{EvalError, MethodResult, SequenceResult, SmoothingSpline};

/// Smoothing strengths for translation and rotation (λ of [`SmoothingSpline`], time in seconds).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SmoothingLambdas {
    /// λ for the three position coordinates (m² s³ per … — the units of `∫ f''²`).
    pub translation: f64,
    /// λ for the four quaternion components.
    pub rotation: f64,
}

/// Smooth one sequence of estimates. Frames without an estimate are left out of the fit and
/// receive the spline's value at their time; with no estimate at all the sequence is returned
/// unchanged. `times` must be strictly increasing.
pub fn smooth_sequence(
    times: &[f64],
    estimates: &[Option<CamToWorld>],
    lambdas: SmoothingLambdas,
) -> Result<Vec<Option<CamToWorld>>, EvalError> {
    if times.len() != estimates.len() {
        return Err(EvalError::Invalid(format!(
            "smoothing: {} timestamps but {} estimates",
            times.len(),
            estimates.len()
        )));
    }
    let known: Vec<(f64, CamToWorld)> = times
        .iter()
        .zip(estimates)
        .filter_map(|(t, e)| e.map(|e| (*t, e)))
        .collect();
    if known.is_empty() {
        return Ok(estimates.to_vec());
    }
    let kt: Vec<f64> = known.iter().map(|(t, _)| *t).collect();
    let quats = consistent_signs(known.iter().map(|(_, p)| p.orientation()));
    let pos: Vec<[f64; 3]> = known.iter().map(|(_, p)| p.position()).collect();
    let pos_splines: Vec<SmoothingSpline> = (0..3)
        .map(|a| {
            SmoothingSpline::fit(
                &kt,
                &pos.iter().map(|p| p[a]).collect::<Vec<_>>(),
                lambdas.translation,
            )
        })
        .collect::<Result<_, _>>()?;
    let rot_splines: Vec<SmoothingSpline> = (0..4)
        .map(|c| {
            SmoothingSpline::fit(
                &kt,
                &quats.iter().map(|q| q[c]).collect::<Vec<_>>(),
                lambdas.rotation,
            )
        })
        .collect::<Result<_, _>>()?;
    let nearest_known = |t: f64| -> Quat {
        let i = kt.partition_point(|&v| v < t).min(kt.len() - 1);
        known[i].1.orientation()
    };
    Ok(times
        .iter()
        .map(|&t| {
            let p = [
                pos_splines[0].eval(t),
                pos_splines[1].eval(t),
                pos_splines[2].eval(t),
            ];
            let c: Vec<f64> = rot_splines.iter().map(|s| s.eval(t)).collect();
            // A smoothed quaternion can only vanish if the estimates flip by ~180° within a few
            // frames; the nearest raw estimate is then the honest answer.
            let q = Quat::from_wxyz(c[0], c[1], c[2], c[3]).unwrap_or_else(|_| nearest_known(t));
            Some(CamToWorld(Pose::new(q.canonical(), p)))
        })
        .collect())
}

/// Quaternion components (`w x y z`) with each sign chosen to agree with its predecessor.
pub fn consistent_signs(quats: impl IntoIterator<Item = Quat>) -> Vec<[f64; 4]> {
    let mut out: Vec<[f64; 4]> = Vec::new();
    for q in quats {
        let mut c = q.to_wxyz();
        if let Some(prev) = out.last() {
            let dot: f64 = (0..4).map(|i| prev[i] * c[i]).sum();
            if dot < 0.0 {
                c = c.map(|v| -v);
            }
        }
        out.push(c);
    }
    out
}

/// Apply the smoothing baseline to every sequence of a per-frame method, naming the result.
pub fn smooth_method(
    input: &MethodResult,
    lambdas: SmoothingLambdas,
    name: &str,
) -> Result<MethodResult, EvalError> {
    let sequences = input
        .sequences
        .iter()
        .map(|s| Ok(s.with_estimates(&smooth_sequence(&s.timestamps(), &s.estimates(), lambdas)?)))
        .collect::<Result<_, EvalError>>()?;
    Ok(MethodResult {
        method: name.to_string(),
        sequences,
    })
}

/// The default λ grid: 10⁻⁹ … 10¹, four values per decade (times in seconds; at 30 fps λ ≪ h³ ≈
/// 4·10⁻⁵ interpolates and λ ≫ 1 fits nearly a straight line over a few seconds).
pub fn default_lambda_grid() -> Vec<f64> {
    (0..=40).map(|k| 10f64.powf(-9.0 + k as f64 / 4.0)).collect()
}

/// The outcome of the λ search: the median errors for every grid value, and the choice.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LambdaSearch {
    /// The grid searched.
    pub grid: Vec<f64>,
    /// Median translation error (m) over the selection frames, per grid value.
    pub median_translation_m: Vec<f64>,
    /// Median rotation error (°) over the selection frames, per grid value.
    pub median_rotation_deg: Vec<f64>,
    /// The λ minimising each median (the smallest such λ on ties).
    pub chosen: SmoothingLambdas,
    /// Frames the choice was made on.
    pub frames: usize,
}

/// Choose λ for translation and for rotation on `selection` — per-frame predictions on training
/// or validation sequences, with their ground truth — minimising the median error. Never pass
/// the test split here.
pub fn select_lambdas(selection: &[SequenceResult], grid: &[f64]) -> Result<LambdaSearch, EvalError> {
    if grid.is_empty() {
        return Err(EvalError::Invalid("λ search: empty grid".into()));
    }
    let frames = selection
        .iter()
        .flat_map(|s| &s.frames)
        .filter(|f| f.estimate.is_some())
        .count();
    if frames == 0 {
        return Err(EvalError::Invalid(
            "λ search: no selection frames with an estimate".into(),
        ));
    }
    let mut mt = Vec::with_capacity(grid.len());
    let mut mr = Vec::with_capacity(grid.len());
    for &lam in grid {
        let lambdas = SmoothingLambdas {
            translation: lam,
            rotation: lam,
        };
        let mut te = Vec::new();
        let mut re = Vec::new();
        for s in selection {
            let smoothed = s.with_estimates(&smooth_sequence(&s.timestamps(), &s.estimates(), lambdas)?);
            for (f, orig) in smoothed.frames.iter().zip(&s.frames) {
                if orig.estimate.is_some()
                    && let Some(e) = f.error()
                {
                    te.push(e.translation_m);
                    re.push(e.rotation_deg);
                }
            }
        }
        mt.push(median(&te));
        mr.push(median(&re));
    }
    let argmin = |v: &[f64]| {
        let mut best = 0;
        for i in 1..v.len() {
            if v[i] < v[best] {
                best = i;
            }
        }
        grid[best]
    };
    let chosen = SmoothingLambdas {
        translation: argmin(&mt),
        rotation: argmin(&mr),
    };
    Ok(LambdaSearch {
        grid: grid.to_vec(),
        median_translation_m: mt,
        median_rotation_deg: mr,
        chosen,
        frames,
    })
}
