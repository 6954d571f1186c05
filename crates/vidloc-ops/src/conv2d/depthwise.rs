//! The arithmetic of a depthwise convolution (groups `= C_in = C_out`, weight `[C, 1, kh, kw]`):
//! each channel plane convolved with its own kernel, directly — no column matrix and no product,
//! since a depthwise layer has only `kh·kw` multiply-adds per output, too few for a gemm to pay.
//!
//! Why: burn-flex runs a grouped convolution as one small gemm per channel and its backward as
//! grouped transposed convolutions; EfficientNet-Lite0's 16 depthwise layers on that path put its
//! training step at 0.28× PyTorch (`vidloc bench`).
//!
//! Layout: a plane is first copied into a zero-padded buffer split by row and column phase of
//! the stride ([`Phases`]): padded pixel `(i·s_h + r, j·s_w + q)` sits in block `(q, r)` at row
//! `i`, column `j`, each block row `len = W_out + (kw − 1) / s_w` long. Then, for output rows
//! `len` wide (the `len − W_out` extra columns are computed and dropped), the whole output plane
//! is one weighted sum of `kh·kw` contiguous runs of that buffer, one per tap, whatever the stride
//! and padding: [`weighted_sum`] accumulates [`LANES`] outputs at a time in registers over the taps.
//!
//! Backward, from `G = ∂L/∂output` copied into the same `len`-wide rows with zeros in the extra
//! columns (so nothing dropped leaks back):
//! - `∂L/∂W[tap] = Σ_n Σ_u G[u]·buffer[tap + u]`: a dot product per tap per plane, summed over
//!   the batch in order at the end;
//! - `∂L/∂x`: each phase block of the padded input's gradient is again a weighted sum of shifted
//!   runs of `G` (the adjoint of the forward sum), then added back onto the unpadded plane.
//!
//! The per-plane loops run compiled for AVX2 where the CPU has it ([`crate::simd`]).
//!
//! Threads: the `N·C` planes are independent tasks (batch 1 has `C` of them, so a single image
//! uses every core), each with its own scratch buffers.

use burn::backend::flex::FlexTensor;
use rayon::prelude::*;

use super::geometry::{Epilogue, Geometry};
use crate::flex_buffers::{contiguous, f32s, flex};
use crate::simd;
use crate::window::{gather_padded, scatter_add, valid_range};

/// Outputs accumulated together in registers: four independent AVX (eight SSE) accumulators,
/// so the adds of successive taps need not wait on each other (16 gave the AVX2 copy only two
/// chains; on the loaded machine the difference was within the noise of CPU-time A/B runs).
const LANES: usize = 32;

/// Output values a parallel task should cover at least, so that rayon's per-task cost stays
/// small next to the work on late layers' 7×7 planes.
const MIN_TASK_OUTPUTS: usize = 4096;

/// The padded, phase-split layout of one plane (see the module docs).
#[derive(Clone, Copy, Debug)]
struct Phases {
    /// Column phases in use: `min(s_w, kw)` (a phase no tap reads is not stored).
    col_phases: usize,
    /// Row phases in use: `min(s_h, kh)`.
    row_phases: usize,
    /// Rows per phase block: `H_out + (kh − 1) / s_h`.
    rows: usize,
    /// Row length: `W_out + (kw − 1) / s_w`.
    len: usize,
}

impl Phases {
    fn of(g: &Geometry) -> Self {
        Phases {
            col_phases: g.stride_w.min(g.kernel_w),
            row_phases: g.stride_h.min(g.kernel_h),
            rows: g.out_h + (g.kernel_h - 1) / g.stride_h,
            len: g.out_w + (g.kernel_w - 1) / g.stride_w,
        }
    }

    fn block(&self) -> usize {
        self.rows * self.len
    }

    /// Stored values, plus zeros a final [`LANES`]-wide run may read past the last block.
    fn size(&self) -> usize {
        self.col_phases * self.row_phases * self.block() + LANES + self.len
    }

    /// Outputs computed per plane (`len`-wide rows), rounded up to whole runs of [`LANES`].
    fn extended_plane(&self, g: &Geometry) -> usize {
        (g.out_h * self.len).div_ceil(LANES) * LANES
    }

    /// Index of the phase block holding padded pixel `(·, ·)` of kernel tap `(ky, kx)`.
    fn block_of(&self, g: &Geometry, ky: usize, kx: usize) -> usize {
        (kx % g.stride_w) * self.row_phases + ky % g.stride_h
    }

    /// Where tap `(ky, kx)` starts inside its phase block: output `u` (in `len`-wide rows) reads
    /// `buffer[block start + this + u]`.
    fn tap_offset(&self, g: &Geometry, ky: usize, kx: usize) -> usize {
        (ky / g.stride_h) * self.len + kx / g.stride_w
    }

    /// Start of tap `(ky, kx)`'s run in the whole buffer.
    fn tap_start(&self, g: &Geometry, ky: usize, kx: usize) -> usize {
        self.block_of(g, ky, kx) * self.block() + self.tap_offset(g, ky, kx)
    }

    /// For each stored `(block, row)`: the input row it holds (or `None`: padding), the block
    /// columns holding input pixels and the input column of the first of them.
    #[inline(always)]
    fn for_each_row(
        &self,
        g: &Geometry,
        mut f: impl FnMut(usize, Option<usize>, std::ops::Range<usize>, usize),
    ) {
        for q in 0..self.col_phases {
            let (cols, ix0) = valid_range(q as isize - g.pad_left as isize, g.stride_w, g.in_w, self.len);
            for r in 0..self.row_phases {
                let block = q * self.row_phases + r;
                for i in 0..self.rows {
                    let iy = (i * g.stride_h + r)
                        .checked_sub(g.pad_top)
                        .filter(|&iy| iy < g.in_h);
                    f(block * self.rows + i, iy, cols.clone(), ix0);
                }
            }
        }
    }

    /// Copies an input plane `[H, W]` into `buffer` in this layout, zeros included (the buffer
    /// needs no clearing first).
    #[inline(always)]
    fn split(&self, g: &Geometry, plane: &[f32], buffer: &mut Vec<f32>) {
        buffer.resize(self.size(), 0.0);
        let stored = self.col_phases * self.row_phases * self.block();
        buffer[stored..].fill(0.0);
        self.for_each_row(g, |row, iy, cols, ix0| {
            let dst = &mut buffer[row * self.len..][..self.len];
            let Some(iy) = iy else {
                dst.fill(0.0);
                return;
            };
            let src = &plane[iy * g.in_w..(iy + 1) * g.in_w];
            gather_padded(dst, cols, &src[ix0..], g.stride_w);
        });
    }

    /// The adjoint of [`split`](Self::split): adds the input pixels' entries of `buffer` onto
    /// `plane` (`[H, W]`); padding entries are dropped.
    #[inline(always)]
    fn merge_add(&self, g: &Geometry, buffer: &[f32], plane: &mut [f32]) {
        self.for_each_row(g, |row, iy, cols, ix0| {
            if let Some(iy) = iy {
                let src = &buffer[row * self.len..][..self.len];
                let dst = &mut plane[iy * g.in_w..(iy + 1) * g.in_w];
                scatter_add(&mut dst[ix0..], &src[cols], g.stride_w);
            }
        });
    }
}

simd::multiversion! {
    /// `dst[t] = Σ_(o, w) ∈ taps w·data[o + t]`, [`LANES`] outputs at a time in registers.
    /// `dst.len()` is a multiple of [`LANES`] and every run `data[o..o + dst.len()]` exists.
    fn weighted_sum(dst: &mut [f32], data: &[f32], taps: &[(usize, f32)]) {
        for (t0, out) in (0..dst.len()).step_by(LANES).zip(dst.chunks_exact_mut(LANES)) {
            let mut acc = [0.0f32; LANES];
            for &(offset, w) in taps {
                let src = &data[offset + t0..][..LANES];
                for i in 0..LANES {
                    acc[i] += w * src[i];
                }
            }
            out.copy_from_slice(&acc);
        }
    }
}

simd::multiversion! {
    /// `Σ_u a[u]·b[u]` over equal-length slices whose length is a multiple of [`LANES`], in
    /// [`LANES`] partial sums.
    fn dot(a: &[f32], b: &[f32]) -> f32 {
        let mut acc = [0.0f32; LANES];
        for (x, y) in a.chunks_exact(LANES).zip(b.chunks_exact(LANES)) {
            for i in 0..LANES {
                acc[i] += x[i] * y[i];
            }
        }
        acc.iter().sum()
    }
}

simd::multiversion! {
    /// [`Phases::split`], compiled for AVX2 where the CPU has it.
    fn split(layout: &Phases, g: &Geometry, plane: &[f32], buffer: &mut Vec<f32>) {
        layout.split(g, plane, buffer);
    }
}

simd::multiversion! {
    /// [`Phases::merge_add`], compiled for AVX2 where the CPU has it.
    fn merge_add(layout: &Phases, g: &Geometry, buffer: &[f32], plane: &mut [f32]) {
        layout.merge_add(g, buffer, plane);
    }
}

simd::multiversion! {
    /// The first `W_out` of every `len`-wide row of `extended` into the output plane `dst`,
    /// each value `v` as `clamp(v·scale + shift, low, high)`.
    fn store_plane(dst: &mut [f32], extended: &[f32], g: &Geometry, len: usize, epilogue: (f32, f32, f32, f32)) {
        let (scale, shift, low, high) = epilogue;
        for (row, src) in dst.chunks_exact_mut(g.out_w).zip(extended.chunks(len)) {
            for (d, &v) in row.iter_mut().zip(src) {
                *d = (v * scale + shift).max(low).min(high);
            }
        }
    }
}

/// A task's reusable buffers: the phase-split plane and the `len`-wide output or gradient.
#[derive(Default)]
struct Scratch {
    phases: Vec<f32>,
    extended: Vec<f32>,
    taps: Vec<(usize, f32)>,
}

/// Planes per parallel task.
fn min_planes(g: &Geometry) -> usize {
    MIN_TASK_OUTPUTS.div_ceil(g.out_plane()).max(1)
}

/// `x: [N, C, H, W]`, `weight: [C, 1, kh, kw]` → `[N, C, H_out, W_out]`, each channel's values
/// then mapped by the optional per-channel [`Epilogue`] (an eval-mode BatchNorm and its clamp).
pub fn forward(x: &FlexTensor, weight: &[f32], g: &Geometry, epilogue: Option<&Epilogue>) -> FlexTensor {
    let x = contiguous(x);
    let xs = f32s(&x);
    let (layout, kk) = (Phases::of(g), g.kernel_h * g.kernel_w);
    let (channels, p, in_plane) = (g.in_channels, g.out_plane(), g.in_plane());
    let mut out = vec![0.0f32; g.batch * channels * p];
    out.par_chunks_mut(p)
        .enumerate()
        .with_min_len(min_planes(g))
        .for_each_init(Scratch::default, |scratch, (plane, dst)| {
            let c = plane % channels;
            split(
                &layout,
                g,
                &xs[plane * in_plane..][..in_plane],
                &mut scratch.phases,
            );
            scratch.taps.clear();
            let w = &weight[c * kk..(c + 1) * kk];
            for ky in 0..g.kernel_h {
                for kx in 0..g.kernel_w {
                    scratch
                        .taps
                        .push((layout.tap_start(g, ky, kx), w[ky * g.kernel_w + kx]));
                }
            }
            scratch.extended.resize(layout.extended_plane(g), 0.0);
            weighted_sum(&mut scratch.extended, &scratch.phases, &scratch.taps);
            let coefficients = match epilogue {
                Some(e) => (e.scale[c], e.shift[c], e.low, e.high),
                None => (1.0, 0.0, f32::NEG_INFINITY, f32::INFINITY),
            };
            store_plane(dst, &scratch.extended, g, layout.len, coefficients);
        });
    flex(out, [g.batch, channels, g.out_h, g.out_w])
}

/// One plane of `G = ∂L/∂output` (`[H_out, W_out]`) into `len`-wide rows starting at `lead`
/// zeros, zeros in the extra columns and after, `total` values in all.
#[inline(always)]
fn extend_gradient(
    grad: &[f32],
    g: &Geometry,
    layout: &Phases,
    lead: usize,
    total: usize,
    dst: &mut Vec<f32>,
) {
    dst.clear();
    dst.resize(total, 0.0);
    for (oy, row) in grad.chunks_exact(g.out_w).enumerate() {
        dst[lead + oy * layout.len..][..g.out_w].copy_from_slice(row);
    }
}

/// `∂L/∂x` `[N, C, H, W]` from the weights `[C, 1, kh, kw]` and `grad_output: [N, C, H_out, W_out]`.
pub fn input_grad(weight: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (weight, grad) = (contiguous(weight), contiguous(grad_output));
    let (weight, grads) = (f32s(&weight), f32s(&grad));
    let (layout, kk) = (Phases::of(g), g.kernel_h * g.kernel_w);
    let (channels, p, in_plane) = (g.in_channels, g.out_plane(), g.in_plane());
    // Within a phase block, tap (ky, kx) starts at `tap_offset ≤ lead`; the block's gradient at
    // `v` gathers `G[v − tap_offset]`, i.e. `extended[v + lead − tap_offset]`.
    let lead = layout.tap_offset(g, g.kernel_h - 1, g.kernel_w - 1);
    let block_run = layout.block().div_ceil(LANES) * LANES;
    let total = lead + block_run + LANES + layout.len;
    let mut grad_x = vec![0.0f32; g.batch * channels * in_plane];
    grad_x
        .par_chunks_mut(in_plane)
        .enumerate()
        .with_min_len(min_planes(g))
        .for_each_init(Scratch::default, |scratch, (plane, dst)| {
            let c = plane % channels;
            let w = &weight[c * kk..(c + 1) * kk];
            extend_gradient(
                &grads[plane * p..][..p],
                g,
                &layout,
                lead,
                total,
                &mut scratch.extended,
            );
            scratch.phases.resize(
                layout
                    .size()
                    .max(layout.col_phases * layout.row_phases * block_run),
                0.0,
            );
            for q in 0..layout.col_phases {
                for r in 0..layout.row_phases {
                    scratch.taps.clear();
                    for ky in (r..g.kernel_h).step_by(g.stride_h) {
                        for kx in (q..g.kernel_w).step_by(g.stride_w) {
                            let offset = lead - layout.tap_offset(g, ky, kx);
                            scratch.taps.push((offset, w[ky * g.kernel_w + kx]));
                        }
                    }
                    let block = q * layout.row_phases + r;
                    let dst_block = &mut scratch.phases[block * layout.block()..][..block_run];
                    weighted_sum(dst_block, &scratch.extended, &scratch.taps);
                }
            }
            merge_add(&layout, g, &scratch.phases, dst);
        });
    flex(grad_x, [g.batch, channels, g.in_h, g.in_w])
}

/// `∂L/∂W` `[C, 1, kh, kw]` from the input `x: [N, C, H, W]` and `grad_output: [N, C, H_out, W_out]`:
/// per plane one dot product per tap, then summed over the batch in order.
pub fn weight_grad(x: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (x, grad) = (contiguous(x), contiguous(grad_output));
    let (xs, grads) = (f32s(&x), f32s(&grad));
    let (layout, kk) = (Phases::of(g), g.kernel_h * g.kernel_w);
    let (channels, p, in_plane) = (g.in_channels, g.out_plane(), g.in_plane());
    let run = layout.extended_plane(g);
    let mut partial = vec![0.0f32; g.batch * channels * kk];
    partial
        .par_chunks_mut(kk)
        .enumerate()
        .with_min_len(min_planes(g))
        .for_each_init(Scratch::default, |scratch, (plane, dst)| {
            split(
                &layout,
                g,
                &xs[plane * in_plane..][..in_plane],
                &mut scratch.phases,
            );
            extend_gradient(
                &grads[plane * p..][..p],
                g,
                &layout,
                0,
                run,
                &mut scratch.extended,
            );
            for ky in 0..g.kernel_h {
                for kx in 0..g.kernel_w {
                    let start = layout.tap_start(g, ky, kx);
                    dst[ky * g.kernel_w + kx] = dot(&scratch.extended, &scratch.phases[start..start + run]);
                }
            }
        });
    let per_image = channels * kk;
    let mut sum = partial[..per_image].to_vec();
    for image in partial.chunks_exact(per_image).skip(1) {
        sum.iter_mut().zip(image).for_each(|(s, v)| *s += *v);
    }
    flex(sum, [channels, 1, g.kernel_h, g.kernel_w])
}
