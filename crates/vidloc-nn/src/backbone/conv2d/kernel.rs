//! The arithmetic of [`super`]'s convolution: per image, im2col in NCHW order and one matrix
//! product ([`super::gemm`]), and col2im for the input gradient.
//!
//! Layout: for image `n` the column matrix is `[K, P]` with `K = C_in·kh·kw` (rows ordered
//! channel, then kernel row, then kernel column — exactly the order of a PyTorch weight
//! `[C_out, C_in, kh, kw]` flattened to `[C_out, K]`) and `P = H_out·W_out`. Then
//! `output[n] = W[C_out, K] × col[n][K, P]` is already the NCHW output plane block: no weight
//! reordering, no channels-last transposes of the input, no scatter of the product (the three
//! serial passes burn-flex's generic conv spends around its gemm). A stride-1 1×1 convolution
//! without padding needs no column matrix at all: `col[n]` is the input itself.
//!
//! Backward, from `G = ∂L/∂output` as `[N, C_out, P]`:
//! - `∂L/∂W = Σ_n G[n] × col[n]ᵀ` (the column matrix is rebuilt rather than kept from the forward
//!   pass: one more cheap sweep instead of holding `K·P` floats per image per layer);
//! - `∂L/∂col[n] = Wᵀ × G[n]`, scattered back onto the input by [`col2im_image`]. Each input
//!   plane receives only its own `kh·kw` rows, so planes are filled in parallel without races.
//!
//! Threads: with at least as many images as rayon threads each image is one task (its product on
//! that thread, a column buffer per task, weight gradients summed per task and once at the end);
//! a smaller batch (batch 1, latency) runs its images in turn with the product and the column
//! sweeps threaded instead, so the two levels never oversubscribe the pool.

use burn::backend::flex::FlexTensor;
use rayon::prelude::*;

use super::gemm::{View, matmul_into};
use crate::flex_buffers::{contiguous, f32s, flex};

/// Shapes of one 2-D convolution (groups 1, dilation 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Geometry {
    pub batch: usize,
    pub in_channels: usize,
    pub in_h: usize,
    pub in_w: usize,
    pub out_channels: usize,
    pub kernel_h: usize,
    pub kernel_w: usize,
    pub stride_h: usize,
    pub stride_w: usize,
    /// Zero rows above the input.
    pub pad_top: usize,
    /// Zero columns left of the input.
    pub pad_left: usize,
    pub out_h: usize,
    pub out_w: usize,
}

impl Geometry {
    /// Rows of an image's column matrix: `C_in·kh·kw`.
    pub fn k(&self) -> usize {
        self.in_channels * self.kernel_h * self.kernel_w
    }

    /// Output positions per image: `H_out·W_out`.
    pub fn out_plane(&self) -> usize {
        self.out_h * self.out_w
    }

    fn in_plane(&self) -> usize {
        self.in_h * self.in_w
    }

    /// A 1×1, stride-1, unpadded convolution: the column matrix is the input itself.
    pub fn is_pointwise(&self) -> bool {
        self.kernel_h == 1
            && self.kernel_w == 1
            && self.stride_h == 1
            && self.stride_w == 1
            && self.pad_top == 0
            && self.pad_left == 0
            && self.out_h == self.in_h
            && self.out_w == self.in_w
    }

    /// No output position reads padding: the column matrix needs no zeros.
    fn is_unpadded(&self) -> bool {
        self.pad_top == 0
            && self.pad_left == 0
            && (self.out_h - 1) * self.stride_h + self.kernel_h <= self.in_h
            && (self.out_w - 1) * self.stride_w + self.kernel_w <= self.in_w
    }

    /// The output columns `ox` whose input column `ox·stride + kx − pad_left` lies inside the
    /// image, as a half-open range, and the input column of its first element.
    fn valid_columns(&self, kx: usize) -> (std::ops::Range<usize>, usize) {
        let offset = kx as isize - self.pad_left as isize;
        valid_range(offset, self.stride_w, self.in_w, self.out_w)
    }

    fn valid_rows(&self, ky: usize) -> (std::ops::Range<usize>, usize) {
        let offset = ky as isize - self.pad_top as isize;
        valid_range(offset, self.stride_h, self.in_h, self.out_h)
    }
}

/// Outputs `o` in `0..out_len` with `o·stride + offset` in `0..in_len`, and that first input index.
fn valid_range(
    offset: isize,
    stride: usize,
    in_len: usize,
    out_len: usize,
) -> (std::ops::Range<usize>, usize) {
    let stride_i = stride as isize;
    // First o with o·stride + offset ≥ 0.
    let first = if offset >= 0 {
        0
    } else {
        ((-offset + stride_i - 1) / stride_i) as usize
    };
    // Last o with o·stride + offset ≤ in_len − 1, plus one.
    let last_input = in_len as isize - 1 - offset;
    let end = if last_input < 0 {
        0
    } else {
        ((last_input / stride_i) as usize + 1).min(out_len)
    };
    let first = first.min(end);
    let first_input = (first as isize * stride_i + offset).max(0) as usize;
    (first..end, first_input)
}

/// Whether the batch's images are the parallel tasks (each product on one thread), or the images
/// run one after another with each product and column sweep threaded (batch smaller than the pool).
fn per_image_tasks(g: &Geometry) -> bool {
    g.batch >= rayon::current_num_threads()
}

/// Runs `f` on every pair of chunks, in parallel when `parallel`.
fn for_each_chunk_pair<F>(dst: &mut [f32], dst_len: usize, src: &[f32], src_len: usize, parallel: bool, f: F)
where
    F: Fn(&mut [f32], &[f32]) + Sync + Send,
{
    if parallel {
        dst.par_chunks_mut(dst_len)
            .zip(src.par_chunks(src_len))
            .for_each(|(d, s)| f(d, s));
    } else {
        dst.chunks_mut(dst_len)
            .zip(src.chunks(src_len))
            .for_each(|(d, s)| f(d, s));
    }
}

/// `dst[j] = src[j·stride]` for every `j`. Strides 1 and 2 (nearly every convolution here) get
/// loops the compiler vectorises; `perf` showed the generic strided iterator as the hottest
/// function of the small CNN's training step.
fn gather(dst: &mut [f32], src: &[f32], stride: usize) {
    match (stride, dst.split_last_mut()) {
        (_, None) => {}
        (1, _) => dst.copy_from_slice(&src[..dst.len()]),
        (2, Some((last, body))) => {
            for (d, pair) in body.iter_mut().zip(src.chunks_exact(2)) {
                *d = pair[0];
            }
            *last = src[2 * body.len()];
        }
        (_, Some(_)) => {
            for (j, d) in dst.iter_mut().enumerate() {
                *d = src[j * stride];
            }
        }
    }
}

/// `dst[j·stride] += src[j]` for every `j`: the adjoint of [`gather`].
fn scatter_add(dst: &mut [f32], src: &[f32], stride: usize) {
    match (stride, src.split_last()) {
        (_, None) => {}
        (1, _) => {
            for (d, s) in dst[..src.len()].iter_mut().zip(src) {
                *d += *s;
            }
        }
        (2, Some((last, body))) => {
            for (pair, s) in dst.chunks_exact_mut(2).zip(body) {
                pair[0] += *s;
            }
            dst[2 * body.len()] += *last;
        }
        (_, Some(_)) => {
            for (j, s) in src.iter().enumerate() {
                dst[j * stride] += *s;
            }
        }
    }
}

/// One image's column matrix: `x: [C_in, H, W]` → `col: [K, P]` (resized to fit).
fn im2col_image(x: &[f32], g: &Geometry, col: &mut Vec<f32>, parallel: bool) {
    let (kk, p) = (g.kernel_h * g.kernel_w, g.out_plane());
    col.resize(g.k() * p, 0.0);
    if !g.is_unpadded() {
        col.fill(0.0);
    }
    for_each_chunk_pair(col, kk * p, x, g.in_plane(), parallel, |block, src| {
        for ky in 0..g.kernel_h {
            let (rows, iy0) = g.valid_rows(ky);
            for kx in 0..g.kernel_w {
                let (cols, ix0) = g.valid_columns(kx);
                let row = &mut block[(ky * g.kernel_w + kx) * p..][..p];
                for (i, oy) in rows.clone().enumerate() {
                    let iy = iy0 + i * g.stride_h;
                    let src_row = &src[iy * g.in_w..(iy + 1) * g.in_w];
                    let dst = &mut row[oy * g.out_w + cols.start..oy * g.out_w + cols.end];
                    gather(dst, &src_row[ix0..], g.stride_w);
                }
            }
        }
    });
}

/// The adjoint of [`im2col_image`]: adds `col: [K, P]` onto one image's `x: [C_in, H, W]`.
fn col2im_image(col: &[f32], g: &Geometry, x: &mut [f32], parallel: bool) {
    let (kk, p) = (g.kernel_h * g.kernel_w, g.out_plane());
    for_each_chunk_pair(x, g.in_plane(), col, kk * p, parallel, |dst, block| {
        for ky in 0..g.kernel_h {
            let (rows, iy0) = g.valid_rows(ky);
            for kx in 0..g.kernel_w {
                let (cols, ix0) = g.valid_columns(kx);
                let row = &block[(ky * g.kernel_w + kx) * p..][..p];
                for (i, oy) in rows.clone().enumerate() {
                    let iy = iy0 + i * g.stride_h;
                    let dst_row = &mut dst[iy * g.in_w..(iy + 1) * g.in_w];
                    let src = &row[oy * g.out_w + cols.start..oy * g.out_w + cols.end];
                    scatter_add(&mut dst_row[ix0..], src, g.stride_w);
                }
            }
        }
    });
}

/// Image `n`'s column matrix `[K, P]`: its input itself for a pointwise convolution, else built
/// in `col`.
fn image_columns<'a>(
    x: &'a [f32],
    n: usize,
    g: &Geometry,
    col: &'a mut Vec<f32>,
    parallel: bool,
) -> View<'a> {
    let size = g.in_channels * g.in_plane();
    let image = &x[n * size..(n + 1) * size];
    if g.is_pointwise() {
        View::rows(image, g.k(), g.out_plane())
    } else {
        im2col_image(image, g, col, parallel);
        View::rows(col, g.k(), g.out_plane())
    }
}

/// Calls `f(n, chunk_n, col_buffer, threads)` for every image `n` and its `chunk`-sized block of
/// `dst`: images as parallel tasks (each with its own column buffer), or in turn with `threads`.
fn for_each_image<F>(dst: &mut [f32], chunk: usize, g: &Geometry, f: F)
where
    F: Fn(usize, &mut [f32], &mut Vec<f32>, bool) + Sync + Send,
{
    if per_image_tasks(g) {
        let per_task = g.batch.div_ceil(rayon::current_num_threads());
        dst.par_chunks_mut(chunk)
            .enumerate()
            .with_min_len(per_task)
            .for_each_init(Vec::new, |col, (n, block)| f(n, block, col, false));
    } else {
        let mut col = Vec::new();
        for (n, block) in dst.chunks_mut(chunk).enumerate() {
            f(n, block, &mut col, true);
        }
    }
}

/// `x: [N, C_in, H, W]`, `weight: [C_out, C_in, kh, kw]` → `[N, C_out, H_out, W_out]`.
pub(crate) fn forward(x: &FlexTensor, weight: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (x, weight) = (contiguous(x), contiguous(weight));
    let (xs, w) = (f32s(&x), View::rows(f32s(&weight), g.out_channels, g.k()));
    let mut out = vec![0.0f32; g.batch * g.out_channels * g.out_plane()];
    for_each_image(
        &mut out,
        g.out_channels * g.out_plane(),
        g,
        |n, out_n, col, threads| {
            let columns = image_columns(xs, n, g, col, threads);
            matmul_into(out_n, w, columns, false, threads);
        },
    );
    flex(out, [g.batch, g.out_channels, g.out_h, g.out_w])
}

/// `∂L/∂x` `[N, C_in, H, W]` from `grad_output: [N, C_out, H_out, W_out]`.
pub(crate) fn input_grad(weight: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (weight, grad) = (contiguous(weight), contiguous(grad_output));
    let (w_t, grads) = (View::rows(f32s(&weight), g.out_channels, g.k()).t(), f32s(&grad));
    let block = g.out_channels * g.out_plane();
    let mut grad_x = vec![0.0f32; g.batch * g.in_channels * g.in_plane()];
    for_each_image(
        &mut grad_x,
        g.in_channels * g.in_plane(),
        g,
        |n, grad_x_n, col, threads| {
            let grad_n = View::rows(&grads[n * block..(n + 1) * block], g.out_channels, g.out_plane());
            if g.is_pointwise() {
                matmul_into(grad_x_n, w_t, grad_n, false, threads);
            } else {
                col.resize(g.k() * g.out_plane(), 0.0);
                matmul_into(col, w_t, grad_n, false, threads);
                col2im_image(col, g, grad_x_n, threads);
            }
        },
    );
    flex(grad_x, [g.batch, g.in_channels, g.in_h, g.in_w])
}

/// `∂L/∂W` `[C_out, C_in, kh, kw]` from the input `x` and `grad_output: [N, C_out, H_out, W_out]`:
/// `Σ_n G[n] × col[n]ᵀ`, accumulated per task and summed once at the end.
pub(crate) fn weight_grad(x: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (x, grad) = (contiguous(x), contiguous(grad_output));
    let (xs, grads) = (f32s(&x), f32s(&grad));
    let (size, block) = (g.out_channels * g.k(), g.out_channels * g.out_plane());
    let add_image = |acc: &mut [f32], col: &mut Vec<f32>, n: usize, threads: bool| {
        let grad_n = View::rows(&grads[n * block..(n + 1) * block], g.out_channels, g.out_plane());
        let columns = image_columns(xs, n, g, col, threads);
        matmul_into(acc, grad_n, columns.t(), true, threads);
    };
    let sum = if per_image_tasks(g) {
        let per_task = g.batch.div_ceil(rayon::current_num_threads());
        (0..g.batch)
            .into_par_iter()
            .with_min_len(per_task)
            .fold(
                || (vec![0.0f32; size], Vec::new()),
                |(mut acc, mut col), n| {
                    add_image(&mut acc, &mut col, n, false);
                    (acc, col)
                },
            )
            .map(|(acc, _)| acc)
            .reduce_with(|mut a, b| {
                a.iter_mut().zip(&b).for_each(|(a, b)| *a += *b);
                a
            })
            .unwrap_or_else(|| vec![0.0f32; size])
    } else {
        let (mut acc, mut col) = (vec![0.0f32; size], Vec::new());
        for n in 0..g.batch {
            add_image(&mut acc, &mut col, n, true);
        }
        acc
    };
    flex(sum, [g.out_channels, g.in_channels, g.kernel_h, g.kernel_w])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn valid_ranges_match_a_brute_force_count() {
        for in_len in 1..7 {
            for stride in 1..4 {
                for offset in -3isize..3 {
                    for out_len in 0..6 {
                        let (range, first) = valid_range(offset, stride, in_len, out_len);
                        let expected: Vec<usize> = (0..out_len)
                            .filter(|&o| {
                                let i = o as isize * stride as isize + offset;
                                (0..in_len as isize).contains(&i)
                            })
                            .collect();
                        assert_eq!(
                            range.clone().collect::<Vec<_>>(),
                            expected,
                            "{in_len} {stride} {offset} {out_len}"
                        );
                        if let Some(&o) = expected.first() {
                            assert_eq!(first as isize, o as isize * stride as isize + offset);
                        }
                    }
                }
            }
        }
    }
}
