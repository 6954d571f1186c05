//! BatchNorm (+ an optional clamp: ReLU, ReLU6) over contiguous NCHW `f32` buffers: batch statistics, the
//! per-channel affine map, and the closed-form backward pass.
//!
//! Why by hand: burn's generic `batch_norm_train` computes the statistics through transposes,
//! reshapes and reductions that each copy or sweep the activation, and its backward as many
//! again; on a CPU those passes dominated a GoogLeNet training step. Here the forward pass reads
//! the input twice per channel (mean, then centred variance, while the channel is still in
//! cache) and writes the output once; the backward pass reads input and output gradient twice
//! and writes the input gradient once. The sweeps run compiled for AVX2 where the CPU has it
//! ([`crate::simd`]).
//!
//! Layout. The input is `[N, C, H, W]`, seen as `N·C` planes of `P = H·W` contiguous elements;
//! plane `n·C + c` belongs to channel `c`. Statistics run over the `M = N·P` elements of a
//! channel; sums accumulate in `f32` lanes within a plane (so they vectorise) and in `f64` across
//! planes. With `y = x·scale + shift` (`scale = γ/σ`, `shift = β − μ·scale`,
//! `σ = √(var + ε)`, biased `var`), the output `clamp(y, low, high)` and `g = dy` masked to where
//! `low < y < high` (where the clamp is not flat):
//!
//! - `dβ = Σ g`, `dγ = Σ g·x̂` with `x̂ = (x − μ)/σ`;
//! - `dx = (γ/σ)·(g − dβ/M − x̂·dγ/M)`.

use rayon::prelude::*;

use crate::simd;

/// Accumulator lanes of the plane sums (a multiple of the widest f32 vector).
const LANES: usize = 16;

/// Elements a rayon task should at least cover, so small planes are batched together.
const MIN_TASK: usize = 1 << 14;

/// The sizes of an NCHW tensor as the kernel sees them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Planes {
    pub batch: usize,
    pub channels: usize,
    /// `H·W`.
    pub plane: usize,
}

impl Planes {
    /// Elements per channel, `M = N·H·W`.
    fn per_channel(&self) -> usize {
        self.batch * self.plane
    }

    fn len(&self) -> usize {
        self.batch * self.channels * self.plane
    }

    /// Plane `(n, c)` of `values`.
    fn plane_of<'a>(&self, values: &'a [f32], n: usize, c: usize) -> &'a [f32] {
        let start = (n * self.channels + c) * self.plane;
        &values[start..start + self.plane]
    }

    /// Planes per rayon task in a sweep over planes.
    fn planes_per_task(&self) -> usize {
        MIN_TASK.div_ceil(self.plane).max(1)
    }
}

/// Per-channel mean and biased variance of `x` (`[N, C, H, W]`).
pub fn channel_stats(x: &[f32], dims: Planes) -> (Vec<f32>, Vec<f32>) {
    assert_eq!(x.len(), dims.len());
    let m = dims.per_channel() as f64;
    (0..dims.channels)
        .into_par_iter()
        .map(|c| {
            let sum: f64 = (0..dims.batch).map(|n| lane_sum(dims.plane_of(x, n, c))).sum();
            let mean = (sum / m) as f32;
            let squares: f64 = (0..dims.batch)
                .map(|n| lane_squares(dims.plane_of(x, n, c), mean))
                .sum();
            (mean, (squares / m) as f32)
        })
        .unzip()
}

/// `scale = γ/√(var + ε)` and `shift = β − mean·scale`, per channel.
pub fn affine_coefficients(
    gamma: &[f32],
    beta: &[f32],
    mean: &[f32],
    var: &[f32],
    epsilon: f64,
) -> (Vec<f32>, Vec<f32>) {
    let scale: Vec<f32> = gamma
        .iter()
        .zip(var)
        .map(|(&g, &v)| g / (v + epsilon as f32).sqrt())
        .collect();
    let shift = beta
        .iter()
        .zip(mean)
        .zip(&scale)
        .map(|((&b, &mu), &s)| b - mu * s)
        .collect();
    (scale, shift)
}

/// The clamp after the affine map: `(low, high)`; ReLU is `(0, ∞)`, ReLU6 `(0, 6)`, none `(−∞, ∞)`.
pub type Clamp = (f32, f32);

/// Whether the gradient passes the clamp at output `y` (PyTorch's: not at or beyond a bound).
#[inline(always)]
fn passes((low, high): Clamp, y: f32) -> bool {
    y > low && y < high
}

/// `y = clamp(x·scale + shift, low, high)` per channel.
pub fn apply(x: &[f32], dims: Planes, scale: &[f32], shift: &[f32], (low, high): Clamp) -> Vec<f32> {
    assert_eq!(x.len(), dims.len());
    let mut out = vec![0.0f32; x.len()];
    out.par_chunks_mut(dims.plane)
        .zip(x.par_chunks(dims.plane))
        .enumerate()
        .with_min_len(dims.planes_per_task())
        .for_each(|(index, (out, x))| {
            let c = index % dims.channels;
            affine_clamp(out, x, (scale[c], shift[c]), (low, high));
        });
    out
}

simd::multiversion! {
    /// `out = clamp(x·scale + shift, low, high)` over one plane.
    fn affine_clamp(out: &mut [f32], x: &[f32], affine: (f32, f32), clamp: Clamp) {
        let ((scale, shift), (low, high)) = (affine, clamp);
        out.iter_mut()
            .zip(x)
            .for_each(|(o, &v)| *o = (v * scale + shift).max(low).min(high));
    }
}

simd::multiversion! {
    /// One plane of `dx = k·g + c1·(x − μ) + c0` ([`backward`]), `g = dy` masked by the clamp.
    fn input_grad_plane(
        dx: &mut [f32],
        x: &[f32],
        dy: &[f32],
        coefficients: [f32; 4],
        affine: (f32, f32),
        clamp: Clamp,
    ) {
        let ([k, c1, c0, mean], (scale, shift)) = (coefficients, affine);
        dx.iter_mut().zip(x).zip(dy).for_each(|((d, &v), &g)| {
            let g = if passes(clamp, v * scale + shift) { g } else { 0.0 };
            *d = k * g + c1 * (v - mean) + c0;
        });
    }
}

/// What the forward pass leaves for [`backward`]: the statistics and the affine map it used.
#[derive(Debug, Clone)]
pub struct Stats {
    pub mean: Vec<f32>,
    /// `1/√(var + ε)`.
    pub inv_std: Vec<f32>,
    pub gamma: Vec<f32>,
    pub scale: Vec<f32>,
    pub shift: Vec<f32>,
    pub clamp: Clamp,
}

/// Gradients of a train-mode BatchNorm (+ clamp) with respect to its input `[N, C, H, W]` (when
/// `want_input`), `γ` and `β` (`[C]` each), given the input `x` and the output gradient `dy`.
pub fn backward(
    x: &[f32],
    dy: &[f32],
    dims: Planes,
    stats: &Stats,
    want_input: bool,
) -> (Option<Vec<f32>>, Vec<f32>, Vec<f32>) {
    assert_eq!(x.len(), dims.len());
    assert_eq!(dy.len(), dims.len());
    let (grad_gamma, grad_beta): (Vec<f32>, Vec<f32>) = (0..dims.channels)
        .into_par_iter()
        .map(|c| {
            let (mut sum_g, mut sum_gx) = (0.0f64, 0.0f64);
            for n in 0..dims.batch {
                let (g, gx) = lane_grad_sums(
                    dims.plane_of(x, n, c),
                    dims.plane_of(dy, n, c),
                    stats.mean[c],
                    (stats.scale[c], stats.shift[c]),
                    stats.clamp,
                );
                sum_g += g;
                sum_gx += gx;
            }
            ((sum_gx * stats.inv_std[c] as f64) as f32, sum_g as f32)
        })
        .unzip();
    if !want_input {
        return (None, grad_gamma, grad_beta);
    }

    let m = dims.per_channel() as f32;
    // dx = k·g + c1·(x − μ) + c0 with k = γ/σ, c1 = −k·dγ/(M·σ), c0 = −k·dβ/M.
    let coefficients: Vec<[f32; 4]> = (0..dims.channels)
        .map(|c| {
            let k = stats.gamma[c] * stats.inv_std[c];
            let c1 = -k * stats.inv_std[c] * grad_gamma[c] / m;
            let c0 = -k * grad_beta[c] / m;
            [k, c1, c0, stats.mean[c]]
        })
        .collect();
    let mut dx = vec![0.0f32; x.len()];
    dx.par_chunks_mut(dims.plane)
        .zip(x.par_chunks(dims.plane).zip(dy.par_chunks(dims.plane)))
        .enumerate()
        .with_min_len(dims.planes_per_task())
        .for_each(|(index, (dx, (x, dy)))| {
            let c = index % dims.channels;
            let affine = (stats.scale[c], stats.shift[c]);
            input_grad_plane(dx, x, dy, coefficients[c], affine, stats.clamp);
        });
    (Some(dx), grad_gamma, grad_beta)
}

simd::multiversion! {
    /// `Σ x` in `f32` lanes, returned as `f64`.
    fn lane_sum(x: &[f32]) -> f64 {
        let mut acc = [0.0f32; LANES];
        let chunks = x.chunks_exact(LANES);
        let rest: f64 = chunks.remainder().iter().map(|&v| v as f64).sum();
        for chunk in chunks {
            for (a, &v) in acc.iter_mut().zip(chunk) {
                *a += v;
            }
        }
        acc.iter().map(|&a| a as f64).sum::<f64>() + rest
    }
}

simd::multiversion! {
    /// `Σ (x − mean)²` in `f32` lanes, returned as `f64`.
    fn lane_squares(x: &[f32], mean: f32) -> f64 {
        let mut acc = [0.0f32; LANES];
        let chunks = x.chunks_exact(LANES);
        let rest: f64 = chunks
            .remainder()
            .iter()
            .map(|&v| ((v - mean) * (v - mean)) as f64)
            .sum();
        for chunk in chunks {
            for (a, &v) in acc.iter_mut().zip(chunk) {
                let d = v - mean;
                *a += d * d;
            }
        }
        acc.iter().map(|&a| a as f64).sum::<f64>() + rest
    }
}

simd::multiversion! {
    /// `(Σ g, Σ g·(x − mean))` for one plane, `g = dy` masked to where the clamp passes it.
    fn lane_grad_sums(x: &[f32], dy: &[f32], mean: f32, affine: (f32, f32), clamp: Clamp) -> (f64, f64) {
        let (scale, shift) = affine;
        let mask = |v: f32, g: f32| if passes(clamp, v * scale + shift) { g } else { 0.0 };
        let (mut acc_g, mut acc_gx) = ([0.0f32; LANES], [0.0f32; LANES]);
        let (xs, gs) = (x.chunks_exact(LANES), dy.chunks_exact(LANES));
        let (mut rest_g, mut rest_gx) = (0.0f64, 0.0f64);
        for (&v, &g) in xs.remainder().iter().zip(gs.remainder()) {
            let g = mask(v, g);
            rest_g += g as f64;
            rest_gx += (g * (v - mean)) as f64;
        }
        for (xc, gc) in xs.zip(gs) {
            for i in 0..LANES {
                let g = mask(xc[i], gc[i]);
                acc_g[i] += g;
                acc_gx[i] += g * (xc[i] - mean);
            }
        }
        let total = |acc: [f32; LANES]| acc.iter().map(|&a| a as f64).sum::<f64>();
        (total(acc_g) + rest_g, total(acc_gx) + rest_gx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-checked case: one channel of `[1, 2, 3, 4]` (mean 2.5, variance 1.25).
    #[test]
    fn statistics_of_a_small_channel() {
        let dims = Planes {
            batch: 2,
            channels: 1,
            plane: 2,
        };
        let (mean, var) = channel_stats(&[1.0, 2.0, 3.0, 4.0], dims);
        assert_eq!(mean, vec![2.5]);
        assert_eq!(var, vec![1.25]);
    }
}
