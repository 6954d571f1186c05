//! The arithmetic of [`super`]'s max-pool, one `[H, W]` plane at a time (planes in parallel).
//!
//! Forward is separable: a horizontal pass takes each row's window maxima at the output columns
//! (`[H, W_out]`), a vertical pass takes the maxima of those rows at the output rows. Both are
//! runs of elementwise maxima over contiguous (or stride-2) slices that the compiler vectorises,
//! instead of a scalar loop per output that tracks an index and tests for NaN.
//!
//! Backward needs no stored indices: for each output it finds the first window element (in
//! row-major window order, as PyTorch does) equal to the pooled maximum and adds the output's
//! gradient there.

use burn::backend::flex::FlexTensor;
use rayon::prelude::*;

use crate::flex_buffers::{contiguous, f32s, flex};
use crate::window::{max_gather, valid_range};

/// Shapes of one max-pool (dilation 1, the same zero-free padding on both sides of each axis).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Geometry {
    /// `batch × channels`.
    pub planes: usize,
    pub channels: usize,
    pub in_h: usize,
    pub in_w: usize,
    pub kernel_h: usize,
    pub kernel_w: usize,
    pub stride_h: usize,
    pub stride_w: usize,
    pub pad_h: usize,
    pub pad_w: usize,
    pub out_h: usize,
    pub out_w: usize,
}

impl Geometry {
    fn in_plane(&self) -> usize {
        self.in_h * self.in_w
    }

    fn out_plane(&self) -> usize {
        self.out_h * self.out_w
    }

    fn columns(&self, kx: usize) -> (std::ops::Range<usize>, usize) {
        valid_range(
            kx as isize - self.pad_w as isize,
            self.stride_w,
            self.in_w,
            self.out_w,
        )
    }

    fn rows(&self, ky: usize) -> (std::ops::Range<usize>, usize) {
        valid_range(
            ky as isize - self.pad_h as isize,
            self.stride_h,
            self.in_h,
            self.out_h,
        )
    }
}

/// One plane: `src: [H, W]` → `dst: [H_out, W_out]`, `rows` a scratch buffer.
fn pool_plane(src: &[f32], dst: &mut [f32], rows: &mut Vec<f32>, g: &Geometry) {
    rows.clear();
    rows.resize(g.in_h * g.out_w, f32::NEG_INFINITY);
    for kx in 0..g.kernel_w {
        let (cols, ix0) = g.columns(kx);
        for (row, src_row) in rows.chunks_exact_mut(g.out_w).zip(src.chunks_exact(g.in_w)) {
            max_gather(&mut row[cols.clone()], &src_row[ix0..], g.stride_w);
        }
    }
    dst.fill(f32::NEG_INFINITY);
    for ky in 0..g.kernel_h {
        let (out_rows, iy0) = g.rows(ky);
        for (i, oy) in out_rows.enumerate() {
            let iy = iy0 + i * g.stride_h;
            let pooled = &rows[iy * g.out_w..(iy + 1) * g.out_w];
            max_gather(&mut dst[oy * g.out_w..(oy + 1) * g.out_w], pooled, 1);
        }
    }
}

/// `x: [N, C, H, W]` → `[N, C, H_out, W_out]`.
pub fn forward(x: &FlexTensor, g: &Geometry) -> FlexTensor {
    let x = contiguous(x);
    let mut out = vec![0.0f32; g.planes * g.out_plane()];
    out.par_chunks_mut(g.out_plane())
        .zip(f32s(&x).par_chunks(g.in_plane()))
        .for_each_init(Vec::new, |rows, (dst, src)| pool_plane(src, dst, rows, g));
    flex(out, [g.planes / g.channels, g.channels, g.out_h, g.out_w])
}

/// `∂L/∂x` `[N, C, H, W]` from the input, the pooled output and `grad_output`.
pub fn backward(x: &FlexTensor, output: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (x, output, grad) = (contiguous(x), contiguous(output), contiguous(grad_output));
    let mut grad_x = vec![0.0f32; g.planes * g.in_plane()];
    let sources = f32s(&x)
        .par_chunks(g.in_plane())
        .zip(f32s(&output).par_chunks(g.out_plane()))
        .zip(f32s(&grad).par_chunks(g.out_plane()));
    grad_x
        .par_chunks_mut(g.in_plane())
        .zip(sources)
        .for_each(|(dst, ((src, pooled), grad))| {
            for oy in 0..g.out_h {
                for ox in 0..g.out_w {
                    let at = argmax(src, pooled[oy * g.out_w + ox], oy, ox, g);
                    dst[at] += grad[oy * g.out_w + ox];
                }
            }
        });
    flex(grad_x, [g.planes / g.channels, g.channels, g.in_h, g.in_w])
}

/// The plane index of the first element of output `(oy, ox)`'s window equal to `max` (the window's
/// first valid element when none is, which only a NaN input causes).
fn argmax(src: &[f32], max: f32, oy: usize, ox: usize, g: &Geometry) -> usize {
    let (y0, x0) = (oy * g.stride_h, ox * g.stride_w);
    let ys = y0.max(g.pad_h) - g.pad_h..(y0 + g.kernel_h).min(g.in_h + g.pad_h) - g.pad_h;
    let xs = x0.max(g.pad_w) - g.pad_w..(x0 + g.kernel_w).min(g.in_w + g.pad_w) - g.pad_w;
    let first = ys.start * g.in_w + xs.start;
    for iy in ys {
        for ix in xs.clone() {
            if src[iy * g.in_w + ix] == max {
                return iy * g.in_w + ix;
            }
        }
    }
    first
}
