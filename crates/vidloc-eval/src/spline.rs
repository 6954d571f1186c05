//! Cubic smoothing splines in Reinsch form, the same estimator as scipy's
//! `make_smoothing_spline(x, y, w, lam)`: the function `f` minimising
//!
//! `Σᵢ wᵢ (yᵢ − f(xᵢ))² + λ ∫ f''(u)² du`,
//!
//! which is the natural cubic spline with knots at the `xᵢ`. With `h` the knot spacings, `Q`
//! (n × n−2) the second-difference matrix and `R` (n−2 × n−2) the tridiagonal spline Gram
//! matrix (Green & Silverman 1994, §2.3), the second derivatives `γ` at the interior knots solve
//! the banded system `(R + λ QᵀW⁻¹Q) γ = Qᵀy`, and the fitted values are `g = y − λ W⁻¹Q γ`.
//! The system is pentadiagonal and positive definite, so a banded Cholesky solves it in O(n).
//!
//! λ = 0 interpolates; λ → ∞ tends to the weighted least-squares line (a line has no curvature,
//! so data on a line is returned unchanged for every λ).

use crate::EvalError;

/// A fitted natural cubic spline: values `g` and second derivatives `gamma` at the knots `x`
/// (`gamma` is zero at both ends).
#[derive(Debug, Clone, PartialEq)]
pub struct SmoothingSpline {
    x: Vec<f64>,
    g: Vec<f64>,
    gamma: Vec<f64>,
}

impl SmoothingSpline {
    /// Fit with unit weights.
    pub fn fit(x: &[f64], y: &[f64], lambda: f64) -> Result<SmoothingSpline, EvalError> {
        SmoothingSpline::fit_weighted(x, y, &vec![1.0; x.len()], lambda)
    }

    /// Fit with weights `w` (all positive). `x` must be strictly increasing and finite.
    pub fn fit_weighted(x: &[f64], y: &[f64], w: &[f64], lambda: f64) -> Result<SmoothingSpline, EvalError> {
        let n = x.len();
        if y.len() != n || w.len() != n {
            return Err(EvalError::Invalid(format!(
                "smoothing spline: {n} knots but {} values and {} weights",
                y.len(),
                w.len()
            )));
        }
        if n == 0 {
            return Err(EvalError::Invalid("smoothing spline: no data points".into()));
        }
        if !(lambda >= 0.0 && lambda.is_finite()) {
            return Err(EvalError::Invalid(format!(
                "smoothing spline: λ must be finite and ≥ 0, got {lambda}"
            )));
        }
        if x.iter().chain(y).chain(w).any(|v| !v.is_finite()) || w.iter().any(|&v| v <= 0.0) {
            return Err(EvalError::Invalid(
                "smoothing spline: non-finite data or non-positive weight".into(),
            ));
        }
        if let Some(i) = (1..n).find(|&i| x[i] <= x[i - 1]) {
            return Err(EvalError::Invalid(format!(
                "smoothing spline: x must be strictly increasing, but x[{}] = {} ≥ x[{i}] = {}",
                i - 1,
                x[i - 1],
                x[i]
            )));
        }
        if n <= 2 {
            // A line through ≤ 2 points has zero curvature: it is the minimiser for any λ.
            return Ok(SmoothingSpline {
                x: x.to_vec(),
                g: y.to_vec(),
                gamma: vec![0.0; n],
            });
        }
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let m = n - 2;
        // Column j of Q (interior knot j+1) has entries at rows j, j+1, j+2.
        let q = |j: usize| -> [f64; 3] { [1.0 / h[j], -1.0 / h[j] - 1.0 / h[j + 1], 1.0 / h[j + 1]] };
        // Band storage of the symmetric matrix A = R + λ QᵀW⁻¹Q: a[d][j] = A[j][j+d], d = 0, 1, 2.
        let mut a = [vec![0.0; m], vec![0.0; m], vec![0.0; m]];
        #[allow(clippy::needless_range_loop)] // two bands from one index reads clearer than zips
        for j in 0..m {
            a[0][j] = (h[j] + h[j + 1]) / 3.0;
            if j + 1 < m {
                a[1][j] = h[j + 1] / 6.0;
            }
        }
        for j in 0..m {
            let qj = q(j);
            for (d, band) in a.iter_mut().enumerate() {
                let k = j + d;
                if k >= m {
                    break;
                }
                let qk = q(k);
                // (QᵀW⁻¹Q)[j][k] = Σ_rows Q[r][j] Q[r][k] / w[r]; rows of j: j..j+2, rows of k: k..k+2.
                let mut s = 0.0;
                for (rj, qv) in qj.iter().enumerate() {
                    let r = j + rj;
                    if r >= k && r < k + 3 {
                        s += qv * qk[r - k] / w[r];
                    }
                }
                band[j] += lambda * s;
            }
        }
        let rhs: Vec<f64> = (0..m)
            .map(|j| {
                let qj = q(j);
                qj[0] * y[j] + qj[1] * y[j + 1] + qj[2] * y[j + 2]
            })
            .collect();
        let inner = solve_banded_spd(&mut a, rhs)?;
        let mut g = y.to_vec();
        for (j, gj) in inner.iter().enumerate() {
            let qj = q(j);
            for (r, qv) in qj.iter().enumerate() {
                g[j + r] -= lambda * qv * gj / w[j + r];
            }
        }
        let mut gamma = vec![0.0; n];
        gamma[1..n - 1].copy_from_slice(&inner);
        Ok(SmoothingSpline {
            x: x.to_vec(),
            g,
            gamma,
        })
    }

    /// Fitted values at the knots.
    pub fn fitted(&self) -> &[f64] {
        &self.g
    }

    /// Evaluate at `t`: the cubic between knots, linear continuation outside them.
    pub fn eval(&self, t: f64) -> f64 {
        let (x, g, c) = (&self.x, &self.g, &self.gamma);
        let n = x.len();
        if n == 1 {
            return g[0];
        }
        if t <= x[0] {
            let h = x[1] - x[0];
            let slope = (g[1] - g[0]) / h - h * c[1] / 6.0;
            return g[0] + slope * (t - x[0]);
        }
        if t >= x[n - 1] {
            let h = x[n - 1] - x[n - 2];
            let slope = (g[n - 1] - g[n - 2]) / h + h * c[n - 2] / 6.0;
            return g[n - 1] + slope * (t - x[n - 1]);
        }
        let i = x.partition_point(|&v| v <= t).saturating_sub(1).min(n - 2);
        let h = x[i + 1] - x[i];
        let (a, b) = (t - x[i], x[i + 1] - t);
        (a * g[i + 1] + b * g[i]) / h - a * b / 6.0 * ((1.0 + a / h) * c[i + 1] + (1.0 + b / h) * c[i])
    }
}

/// Solve `A z = rhs` for a symmetric positive-definite matrix of half-bandwidth 2 in band storage
/// (`a[d][j] = A[j][j+d]`), by banded Cholesky `A = L Lᵀ`. Overwrites `a` with `L`.
fn solve_banded_spd(a: &mut [Vec<f64>; 3], mut rhs: Vec<f64>) -> Result<Vec<f64>, EvalError> {
    let m = rhs.len();
    // l[d][j] = L[j+d][j].
    for j in 0..m {
        let mut diag = a[0][j];
        for d in 1..=2 {
            if j >= d {
                diag -= a[d][j - d] * a[d][j - d];
            }
        }
        if diag.is_nan() || diag <= 0.0 {
            return Err(EvalError::Invalid(
                "smoothing spline: system not positive definite".into(),
            ));
        }
        let ljj = diag.sqrt();
        a[0][j] = ljj;
        for d in 1..=2 {
            if j + d >= m {
                break;
            }
            // L[j+d][j] = (A[j+d][j] − Σ_k L[j+d][k] L[j][k]) / L[j][j], k over j+d−2 .. j−1.
            let mut v = a[d][j];
            if d == 1 && j >= 1 {
                v -= a[2][j - 1] * a[1][j - 1];
            }
            a[d][j] = v / ljj;
        }
    }
    for j in 0..m {
        let mut v = rhs[j];
        for d in 1..=2 {
            if j >= d {
                v -= a[d][j - d] * rhs[j - d];
            }
        }
        rhs[j] = v / a[0][j];
    }
    for j in (0..m).rev() {
        let mut v = rhs[j];
        for d in 1..=2 {
            if j + d < m {
                v -= a[d][j] * rhs[j + d];
            }
        }
        rhs[j] = v / a[0][j];
    }
    Ok(rhs)
}
