//! A matrix product with few rows, `[m, k] × [k, n]` for `m` about the batch size (1–8), against
//! a right-hand matrix packed once and reused: the LSTM's per-step recurrent products
//! (`h_{s-1} · W` forward, `dpre_s · Wᵀ` in back-propagation through time).
//!
//! Why not [`crate::gemm`]: the general product re-derives its blocking for every call and, at
//! `m = 4`, runs a 16×4 micro-kernel with six loads per eight multiply-adds. Under `perf` on the
//! BiLSTM bench the recurrent products held most of the recurrence's samples. Here the right-hand
//! matrix is laid out once per sequence in panels of [`PANEL`] columns (each panel's rows
//! contiguous, so a step reads the weights front to back), and each panel is swept once per group
//! of four left-hand rows with all `4 × PANEL` sums in registers: two loads and four broadcasts per
//! eight multiply-adds, no per-call set-up.
//!
//! Arithmetic: each output is `dst + Σ_p a[r,p]·b[p,c]` summed in order `p = 0, 1, …`, each
//! product rounded, then added (no fused multiply-add, as [`crate::simd`] explains, so the AVX2 and
//! baseline copies give the same bits). At the bench's `[4, 256] × [256, 1024]` it took 34 µs a
//! product against gemm's 68 µs (best of 20 × 50 calls, weights in cache, this 2-core EPYC). The result does not depend on `m` or the panel; it
//! differs from [`crate::gemm`]'s order by rounding only (tests bound it).

use crate::gemm::View;
use crate::simd;

/// Columns per panel of a [`Packed`] matrix: two 8-lane AVX registers.
pub const PANEL: usize = 16;

/// Left-hand rows swept together over one panel.
const ROWS: usize = 4;

/// A `k × n` matrix in panels of [`PANEL`] columns: element `(p, c)` at
/// `(c / PANEL · k + p) · PANEL + c % PANEL`; the last panel is zero-padded.
#[derive(Clone, Debug)]
pub struct Packed {
    values: Vec<f32>,
    rows: usize,
    cols: usize,
}

impl Packed {
    /// Packs the matrix that `b` views (any strides, so a transpose packs without a copy first).
    pub fn new(b: View<'_>) -> Packed {
        let (rows, cols) = (b.rows, b.cols);
        let panels = cols.div_ceil(PANEL);
        let mut values = vec![0.0f32; panels * rows * PANEL];
        for (panel, block) in values.chunks_exact_mut(rows * PANEL).enumerate() {
            let col0 = panel * PANEL;
            let width = PANEL.min(cols - col0);
            if b.col_stride == 1 {
                // Row-major source: each panel row is one run of the source row.
                for (p, row) in block.chunks_exact_mut(PANEL).enumerate() {
                    let start = p * b.row_stride + col0;
                    if width == PANEL {
                        // A fixed-size copy, inlined (a call per 16 floats was half the packing).
                        row.copy_from_slice(&b.values[start..start + PANEL]);
                    } else {
                        row[..width].copy_from_slice(&b.values[start..start + width]);
                    }
                }
            } else {
                // Any other source (a transpose): read each source column front to back.
                for j in 0..width {
                    let column = (col0 + j) * b.col_stride;
                    for (p, row) in block.chunks_exact_mut(PANEL).enumerate() {
                        row[j] = b.values[column + p * b.row_stride];
                    }
                }
            }
        }
        Packed { values, rows, cols }
    }

    /// Rows `k` of the packed matrix.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Columns `n` of the packed matrix.
    pub fn cols(&self) -> usize {
        self.cols
    }
}

simd::multiversion! {
    /// `dst ← a × b` (or `dst ← dst + a × b` when `accumulate`), on the calling thread.
    ///
    /// - `a`: `m × k` row-major (`m = a.len() / k`); `dst`: `m × n` row-major
    ///
    /// # Panics
    /// When the sizes disagree.
    pub fn skinny_into(dst: &mut [f32], a: &[f32], b: &Packed, accumulate: bool) {
        let (k, n) = (b.rows, b.cols);
        assert!(k > 0 && a.len().is_multiple_of(k), "left-hand size is not a multiple of k");
        let m = a.len() / k;
        assert_eq!(dst.len(), m * n, "destination size differs from the product");
        for (a_rows, dst_rows) in a.chunks(ROWS * k).zip(dst.chunks_mut(ROWS * n)) {
            match a_rows.len() / k {
                4 => rows_times_panels::<4>(dst_rows, a_rows, b, accumulate),
                3 => rows_times_panels::<3>(dst_rows, a_rows, b, accumulate),
                2 => rows_times_panels::<2>(dst_rows, a_rows, b, accumulate),
                _ => rows_times_panels::<1>(dst_rows, a_rows, b, accumulate),
            }
        }
    }
}

/// `R` rows of `a` (`R × k`) times every panel of `b`, into `dst` (`R × n`).
#[inline(always)]
fn rows_times_panels<const R: usize>(dst: &mut [f32], a: &[f32], b: &Packed, accumulate: bool) {
    let (k, n) = (b.rows, b.cols);
    let rows: [&[f32]; R] = std::array::from_fn(|r| &a[r * k..(r + 1) * k]);
    for (panel, weights) in b.values.chunks_exact(k * PANEL).enumerate() {
        let col0 = panel * PANEL;
        let width = PANEL.min(n - col0);
        let mut acc = [[0.0f32; PANEL]; R];
        if accumulate {
            for (r, sums) in acc.iter_mut().enumerate() {
                sums[..width].copy_from_slice(&dst[r * n + col0..r * n + col0 + width]);
            }
        }
        for (p, w) in weights.chunks_exact(PANEL).enumerate() {
            for r in 0..R {
                let x = rows[r][p];
                for j in 0..PANEL {
                    acc[r][j] += x * w[j];
                }
            }
        }
        for (r, sums) in acc.iter().enumerate() {
            dst[r * n + col0..r * n + col0 + width].copy_from_slice(&sums[..width]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gemm::matmul_into;

    fn values(len: usize, seed: f32) -> Vec<f32> {
        (0..len).map(|i| (i as f32 * seed).sin()).collect()
    }

    /// The same sums in the same order, written as a triple loop.
    fn in_order(a: &[f32], b: View<'_>, start: &[f32]) -> Vec<f32> {
        let (k, n) = (b.rows, b.cols);
        let m = a.len() / k;
        let mut out = start.to_vec();
        for r in 0..m {
            for c in 0..n {
                for p in 0..k {
                    let w = b.values[p * b.row_stride + c * b.col_stride];
                    out[r * n + c] += a[r * k + p] * w;
                }
            }
        }
        out
    }

    /// Every row-group size (1–4 and more), a ragged last panel, plain and transposed right-hand
    /// views: bit-identical to the in-order triple loop, and within 1e-5 of [`matmul_into`].
    #[test]
    fn matches_the_in_order_loop_exactly_and_gemm_within_rounding() {
        let (k, n) = (37, 40); // 40 = two full panels and a ragged one
        let b_values = values(k * n, 0.11);
        for (b, transposed) in [
            (View::rows(&b_values, k, n), false),
            (View::rows(&b_values, n, k).t(), true),
        ] {
            let packed = Packed::new(b);
            for m in [1, 2, 3, 4, 5, 8] {
                let a = values(m * k, 0.37);
                let start = values(m * n, 0.05);
                for accumulate in [false, true] {
                    let mut got = if accumulate {
                        start.clone()
                    } else {
                        vec![f32::NAN; m * n]
                    };
                    skinny_into(&mut got, &a, &packed, accumulate);
                    let zero = vec![0.0; m * n];
                    let exact = in_order(&a, b, if accumulate { &start } else { &zero });
                    assert_eq!(
                        got, exact,
                        "m {m}, transposed {transposed}, accumulate {accumulate}"
                    );
                    let mut reference = if accumulate {
                        start.clone()
                    } else {
                        vec![0.0; m * n]
                    };
                    matmul_into(&mut reference, View::rows(&a, m, k), b, accumulate, false);
                    for (g, e) in got.iter().zip(&reference) {
                        assert!((g - e).abs() < 1e-5, "{g} vs {e}");
                    }
                }
            }
        }
    }

    #[test]
    #[should_panic(expected = "destination")]
    fn a_wrong_destination_is_refused() {
        let packed = Packed::new(View::rows(&[1.0; 6], 2, 3));
        skinny_into(&mut [0.0; 5], &[1.0; 4], &packed, false);
    }
}
