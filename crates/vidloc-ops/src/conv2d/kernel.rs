//! The arithmetic of [`super`]'s convolution: per image, im2col in NCHW order and one matrix
//! product ([`crate::gemm`]), and col2im for the input gradient (both in [`super::columns`]).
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
//! - `∂L/∂col[n] = Wᵀ × G[n]`, scattered back onto the input by [`columns::col2im`]. Each input
//!   plane receives only its own `kh·kw` rows, so planes are filled in parallel without races.
//!
//! Threads: with at least as many images as rayon threads each image is one task (its product on
//! that thread, a column buffer per task, weight gradients summed per task and once at the end);
//! a smaller batch (batch 1, latency) runs its images in turn with the product and the column
//! sweeps threaded instead, so the two levels never oversubscribe the pool.

use burn::backend::flex::FlexTensor;
use rayon::prelude::*;

use super::columns;
use super::geometry::{Epilogue, Geometry};
use crate::flex_buffers::{contiguous, f32s, flex};
use crate::gemm::{View, matmul_into};

/// Output positions one product should cover at least. A product per image over fewer leaves
/// most of gemm's 64-row micro-tiles empty (the small CNN's 6×6 and 3×3 stages, GoogLeNet's 7×7
/// ones), so such images are grouped: their columns side by side in one product.
const MIN_PRODUCT_COLUMNS: usize = 256;

/// How the batch is cut into work: `group` consecutive images share one product, and groups are
/// parallel tasks when `tasks` (else they run in turn, each product and sweep threaded: a batch
/// smaller than the pool, such as batch 1).
#[derive(Clone, Copy, Debug)]
struct Plan {
    group: usize,
    tasks: bool,
}

fn plan(g: &Geometry) -> Plan {
    let threads = rayon::current_num_threads();
    let tasks = g.batch >= threads;
    let per_task = if tasks { g.batch.div_ceil(threads) } else { g.batch };
    let wanted = MIN_PRODUCT_COLUMNS.div_ceil(g.out_plane());
    Plan {
        group: wanted.clamp(1, per_task.max(1)),
        tasks,
    }
}

/// A task's reusable buffers: the column matrix and a regrouped product or gradient.
#[derive(Default)]
struct Scratch {
    col: Vec<f32>,
    tmp: Vec<f32>,
}

/// Images `first..first + len`'s column matrix `[K, len·P]` (image `j` at column `j·P`), built in
/// `col`; a single image of a pointwise convolution is its own column matrix.
fn group_columns<'a>(
    x: &'a [f32],
    first: usize,
    len: usize,
    g: &Geometry,
    col: &'a mut Vec<f32>,
    parallel: bool,
) -> View<'a> {
    let (size, p) = (g.in_channels * g.in_plane(), g.out_plane());
    if len == 1 && g.is_pointwise() {
        return View::rows(&x[first * size..(first + 1) * size], g.k(), p);
    }
    let width = len * p;
    col.resize(g.k() * width, 0.0);
    columns::im2col(&x[first * size..(first + len) * size], g, col, parallel);
    View::rows(col, g.k(), width)
}

/// `[len, C, P]` image blocks → `[C, len·P]` (each channel's rows side by side) in `dst`.
fn regroup<'a>(images: &[f32], len: usize, channels: usize, p: usize, dst: &'a mut Vec<f32>) -> View<'a> {
    let width = len * p;
    dst.resize(channels * width, 0.0);
    for (j, image) in images.chunks_exact(channels * p).enumerate() {
        for (c, plane) in image.chunks_exact(p).enumerate() {
            dst[c * width + j * p..][..p].copy_from_slice(plane);
        }
    }
    View::rows(dst, channels, width)
}

/// The inverse of [`regroup`]: `[C, len·P]` → `[len, C, P]` image blocks.
fn ungroup(grouped: &[f32], images: &mut [f32], channels: usize, p: usize) {
    let width = grouped.len() / channels;
    for (j, image) in images.chunks_exact_mut(channels * p).enumerate() {
        for (c, plane) in image.chunks_exact_mut(p).enumerate() {
            plane.copy_from_slice(&grouped[c * width + j * p..][..p]);
        }
    }
}

/// Calls `f(first, len, block, scratch, threads)` for every group of images `first..first + len`
/// and its block of `dst` (`per_image` values per image), following [`plan`].
fn for_each_group<F>(dst: &mut [f32], per_image: usize, g: &Geometry, f: F)
where
    F: Fn(usize, usize, &mut [f32], &mut Scratch, bool) + Sync + Send,
{
    let plan = plan(g);
    let chunk = plan.group * per_image;
    if plan.tasks {
        let per_task = g
            .batch
            .div_ceil(plan.group)
            .div_ceil(rayon::current_num_threads());
        dst.par_chunks_mut(chunk)
            .enumerate()
            .with_min_len(per_task)
            .for_each_init(Scratch::default, |scratch, (i, block)| {
                f(i * plan.group, block.len() / per_image, block, scratch, false)
            });
    } else {
        let mut scratch = Scratch::default();
        for (i, block) in dst.chunks_mut(chunk).enumerate() {
            f(i * plan.group, block.len() / per_image, block, &mut scratch, true);
        }
    }
}

/// `x: [N, C_in, H, W]`, `weight: [C_out, C_in, kh, kw]` → `[N, C_out, H_out, W_out]`.
pub fn forward(x: &FlexTensor, weight: &FlexTensor, g: &Geometry) -> FlexTensor {
    let weight = contiguous(weight);
    forward_values(x, f32s(&weight), g, None)
}

/// [`forward`] with the weights as values and an optional per-channel [`Epilogue`].
pub fn forward_values(
    x: &FlexTensor,
    weight: &[f32],
    g: &Geometry,
    epilogue: Option<&Epilogue>,
) -> FlexTensor {
    let x = contiguous(x);
    let (xs, w) = (f32s(&x), View::rows(weight, g.out_channels, g.k()));
    let (co, p) = (g.out_channels, g.out_plane());
    let mut out = vec![0.0f32; g.batch * co * p];
    for_each_group(&mut out, co * p, g, |first, len, block, scratch, threads| {
        let Scratch { col, tmp } = scratch;
        let columns = group_columns(xs, first, len, g, col, threads);
        if len == 1 && threads {
            product_by_row_blocks(block, weight, g.k(), columns, epilogue);
            return;
        }
        if len == 1 {
            matmul_into(block, w, columns, false, threads);
        } else {
            tmp.resize(co * len * p, 0.0);
            matmul_into(tmp, w, columns, false, threads);
            ungroup(tmp, block, co, p);
        }
        if let Some(epilogue) = epilogue {
            block
                .chunks_exact_mut(co * p)
                .for_each(|image| epilogue.apply(image, p, 0));
        }
    });
    flex(out, [g.batch, co, g.out_h, g.out_w])
}

/// `dst = W × columns` (then the epilogue) for a lone image, its output channels split into one
/// block per rayon thread, each a single-threaded product: one fork-join per convolution. gemm's
/// own threading synchronises several times per product, and at batch 1 that cost more than it
/// saved (GoogLeNet b1: 36.8 ms on one thread, 54 ms on two).
fn product_by_row_blocks(
    dst: &mut [f32],
    weight: &[f32],
    k: usize,
    columns: View<'_>,
    epilogue: Option<&Epilogue>,
) {
    let n = columns.cols;
    let rows = dst.len() / n;
    let per_block = rows.div_ceil(rayon::current_num_threads()).max(1);
    dst.par_chunks_mut(per_block * n)
        .enumerate()
        .for_each(|(i, block)| {
            let (first, count) = (i * per_block, block.len() / n);
            let w = View::rows(&weight[first * k..(first + count) * k], count, k);
            matmul_into(block, w, columns, false, false);
            if let Some(epilogue) = epilogue {
                epilogue.apply(block, n, first);
            }
        });
}

/// `∂L/∂x` `[N, C_in, H, W]` from `grad_output: [N, C_out, H_out, W_out]`.
pub fn input_grad(weight: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (weight, grad) = (contiguous(weight), contiguous(grad_output));
    let (w_t, grads) = (View::rows(f32s(&weight), g.out_channels, g.k()).t(), f32s(&grad));
    let (co, p, image) = (g.out_channels, g.out_plane(), g.in_channels * g.in_plane());
    let mut grad_x = vec![0.0f32; g.batch * image];
    for_each_group(&mut grad_x, image, g, |first, len, block, scratch, threads| {
        let Scratch { col, tmp } = scratch;
        let grads = &grads[first * co * p..(first + len) * co * p];
        let grad = if len == 1 {
            View::rows(grads, co, p)
        } else {
            regroup(grads, len, co, p, tmp)
        };
        if len == 1 && g.is_pointwise() {
            matmul_into(block, w_t, grad, false, threads);
            return;
        }
        col.resize(g.k() * len * p, 0.0);
        matmul_into(col, w_t, grad, false, threads);
        columns::col2im(col, g, block, threads);
    });
    flex(grad_x, [g.batch, g.in_channels, g.in_h, g.in_w])
}

/// `∂L/∂W` `[C_out, C_in, kh, kw]` from the input `x` and `grad_output: [N, C_out, H_out, W_out]`:
/// `Σ_n G[n] × col[n]ᵀ`, accumulated per task and summed once at the end.
pub fn weight_grad(x: &FlexTensor, grad_output: &FlexTensor, g: &Geometry) -> FlexTensor {
    let (x, grad) = (contiguous(x), contiguous(grad_output));
    let (xs, grads) = (f32s(&x), f32s(&grad));
    let (co, p, size) = (g.out_channels, g.out_plane(), g.out_channels * g.k());
    let plan = plan(g);
    let add_group = |acc: &mut [f32], scratch: &mut Scratch, group: usize, threads: bool| {
        let Scratch { col, tmp } = scratch;
        let first = group * plan.group;
        let len = plan.group.min(g.batch - first);
        let grads = &grads[first * co * p..(first + len) * co * p];
        let grad = if len == 1 {
            View::rows(grads, co, p)
        } else {
            regroup(grads, len, co, p, tmp)
        };
        let columns = group_columns(xs, first, len, g, col, threads);
        matmul_into(acc, grad, columns.t(), true, threads);
    };
    let groups = g.batch.div_ceil(plan.group);
    let sum = if plan.tasks {
        let per_task = groups.div_ceil(rayon::current_num_threads());
        (0..groups)
            .into_par_iter()
            .with_min_len(per_task)
            .fold(
                || (vec![0.0f32; size], Scratch::default()),
                |(mut acc, mut scratch), group| {
                    add_group(&mut acc, &mut scratch, group, false);
                    (acc, scratch)
                },
            )
            .map(|(acc, _)| acc)
            .reduce_with(|mut a, b| {
                a.iter_mut().zip(&b).for_each(|(a, b)| *a += *b);
                a
            })
            .unwrap_or_else(|| vec![0.0f32; size])
    } else {
        let (mut acc, mut scratch) = (vec![0.0f32; size], Scratch::default());
        for group in 0..groups {
            add_group(&mut acc, &mut scratch, group, true);
        }
        acc
    };
    flex(sum, [g.out_channels, g.in_channels, g.kernel_h, g.kernel_w])
}
