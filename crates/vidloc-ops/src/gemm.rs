//! One safe entry to the `gemm` crate (the f32 matrix product burn-flex itself uses), for
//! products written straight into a slice of a larger buffer.
//!
//! Why not burn-flex's `matmul`: it allocates every product as a fresh tensor, through a byte
//! buffer that is then copied once more to meet its alignment, and cannot accumulate into an
//! existing buffer. The hand-written kernels want their products in place: the convolution's
//! per-image blocks and per-task weight gradients, the LSTM's per-step recurrent product added
//! onto the gate pre-activations.

use gemm::Parallelism;

/// A row-major view of a matrix inside a slice: element `(r, c)` at `r·row_stride + c·col_stride`.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    pub values: &'a [f32],
    pub rows: usize,
    pub cols: usize,
    pub row_stride: usize,
    pub col_stride: usize,
}

impl<'a> View<'a> {
    /// A contiguous row-major `rows × cols` matrix.
    pub fn rows(values: &'a [f32], rows: usize, cols: usize) -> Self {
        View {
            values,
            rows,
            cols,
            row_stride: cols,
            col_stride: 1,
        }
    }

    /// The transpose, without moving any value.
    pub fn t(self) -> Self {
        View {
            values: self.values,
            rows: self.cols,
            cols: self.rows,
            row_stride: self.col_stride,
            col_stride: self.row_stride,
        }
    }

    /// Whether every element this view addresses lies inside `values`.
    fn fits(&self) -> bool {
        if self.rows == 0 || self.cols == 0 {
            return true;
        }
        let last = (self.rows - 1) * self.row_stride + (self.cols - 1) * self.col_stride;
        last < self.values.len()
    }
}

/// `dst ← a × b` (or `dst ← dst + a × b` when `accumulate`), `dst` a contiguous row-major
/// `a.rows × b.cols` matrix. `threads`: run the product on rayon's pool (large single products)
/// or on the calling thread (one product per task in a parallel loop).
///
/// # Panics
/// When the shapes disagree or a view reaches outside its slice.
pub fn matmul_into(dst: &mut [f32], a: View<'_>, b: View<'_>, accumulate: bool, threads: bool) {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert_eq!(b.rows, k, "inner dimensions differ");
    assert_eq!(dst.len(), m * n, "destination size differs from the product");
    assert!(a.fits() && b.fits(), "a matrix view reaches outside its values");
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !accumulate {
            dst.fill(0.0);
        }
        return;
    }
    let parallelism = if threads {
        Parallelism::Rayon(0)
    } else {
        Parallelism::None
    };
    #[allow(unsafe_code)]
    // SAFETY: the asserts above establish that every element `gemm` reads (rows < m or k, columns
    // < k or n, at the views' strides) lies inside `a.values` / `b.values`, and that `dst` holds
    // exactly the m × n row-major elements it writes; `dst` is borrowed mutably, so no other
    // reference aliases it while `gemm` runs, and `a`/`b` are shared borrows that cannot overlap it.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            accumulate,
            a.values.as_ptr(),
            a.col_stride as isize,
            a.row_stride as isize,
            b.values.as_ptr(),
            b.col_stride as isize,
            b.row_stride as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            parallelism,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: View<'_>, b: View<'_>) -> Vec<f32> {
        let mut out = vec![0.0; a.rows * b.cols];
        for i in 0..a.rows {
            for j in 0..b.cols {
                for p in 0..a.cols {
                    out[i * b.cols + j] += a.values[i * a.row_stride + p * a.col_stride]
                        * b.values[p * b.row_stride + j * b.col_stride];
                }
            }
        }
        out
    }

    #[test]
    fn products_match_a_triple_loop_for_plain_and_transposed_views() {
        let a_values: Vec<f32> = (0..35).map(|i| (i as f32 * 0.37).sin()).collect();
        let b_values: Vec<f32> = (0..40).map(|i| (i as f32 * 0.11).cos()).collect();
        let a = View::rows(&a_values, 5, 7);
        let b = View::rows(&b_values, 8, 5);
        for (lhs, rhs) in [(a.t(), b.t()), (b, a)] {
            let expected = naive(lhs, rhs);
            let mut got = vec![0.0; expected.len()];
            matmul_into(&mut got, lhs, rhs, false, false);
            for (g, e) in got.iter().zip(&expected) {
                assert!((g - e).abs() < 1e-5, "{g} vs {e}");
            }
            // Accumulating adds the same product once more.
            matmul_into(&mut got, lhs, rhs, true, true);
            for (g, e) in got.iter().zip(&expected) {
                assert!((g - 2.0 * e).abs() < 1e-5, "{g} vs {}", 2.0 * e);
            }
        }
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn a_view_past_its_values_is_refused() {
        let values = vec![0.0f32; 6];
        let a = View {
            values: &values,
            rows: 3,
            cols: 3,
            row_stride: 3,
            col_stride: 1,
        };
        let mut dst = vec![0.0; 9];
        matmul_into(&mut dst, a, View::rows(&[0.0; 9], 3, 3), false, false);
    }
}
