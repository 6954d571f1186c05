//! The column matrix of [`super::kernel`]'s convolution: im2col (input → columns) and its
//! adjoint col2im (column gradients added back onto the input gradient).
//!
//! Two ways to walk a plane, chosen by the output width:
//! - **row by row** for wide outputs: each output row of a kernel tap is one strided copy (or
//!   add) that the compiler vectorises ([`gather_padded`], [`scatter_add`]);
//! - **by table** for narrow ones ([`SourceTable`]): one lookup per element, the table built
//!   once per call and shared by every channel and image. On the small CNN's 6×6 and 3×3
//!   stages the per-row overhead had made the row walk cost 2.9 and 5 ns per element (against
//!   0.8 ns on its 24×24 stage), and im2col held 31 % of its forward pass's samples under
//!   `perf`. With tables, and the group's column matrix written row by row (every image's
//!   part of one row in turn, so each row is one run of whole cache lines), im2col of those
//!   stages took 3.7× (6×6), 4.8× (3×3) and 2.2× (12×12) less time; the 24×24 and 48×48
//!   stages were as fast or faster row by row, so they stay there.
//!
//! Both walks copy the same values and add the same terms in the same order (kernel tap by
//! tap, output positions in order), so results do not depend on the choice (a test compares
//! them bit for bit).

use rayon::prelude::*;

use super::geometry::Geometry;
use crate::window::{gather_padded, scatter_add};

/// Output rows at least this wide are walked row by row, narrower ones by table (see the
/// module docs for the measurement).
const ROW_WALK_FROM_WIDTH: usize = 16;

/// Whether `g`'s planes are walked by [`SourceTable`]: narrow outputs, and planes whose offsets
/// fit the table's `u32` entries below [`SourceTable::PADDING`].
fn by_table(g: &Geometry) -> bool {
    g.out_w < ROW_WALK_FROM_WIDTH && g.in_plane() < SourceTable::PADDING as usize
}

/// The column matrix of `images` (`[len, C_in, H, W]`) into `col` (`[K, len·P]`, already
/// `K·len·P` long): image `j`'s columns at `j·P`, zero where a window reads padding (so `col`
/// needs no clearing first). `parallel`: spread the channels over rayon's threads.
pub(super) fn im2col(images: &[f32], g: &Geometry, col: &mut [f32], parallel: bool) {
    if by_table(g) {
        im2col_by_table(images, g, col, parallel);
    } else {
        im2col_by_rows(images, g, col, parallel);
    }
}

/// Adds image `j`'s columns of `col` (`[K, len·P]`, at `j·P`) onto its gradient in `images`
/// (`[len, C_in, H, W]`): the adjoint of [`im2col`].
pub(super) fn col2im(col: &[f32], g: &Geometry, images: &mut [f32], parallel: bool) {
    let (p, size) = (g.out_plane(), g.in_channels * g.in_plane());
    let width = images.len() / size * p;
    let sources = by_table(g).then(|| SourceTable::new(g));
    for (j, image) in images.chunks_exact_mut(size).enumerate() {
        match &sources {
            Some(sources) => col2im_by_table(col, g, sources, image, width, j * p, parallel),
            None => col2im_by_rows(col, g, image, width, j * p, parallel),
        }
    }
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

/// [`im2col`] image by image, each plane output row by output row.
fn im2col_by_rows(images: &[f32], g: &Geometry, col: &mut [f32], parallel: bool) {
    let (kk, p, size) = (
        g.kernel_h * g.kernel_w,
        g.out_plane(),
        g.in_channels * g.in_plane(),
    );
    let width = images.len() / size * p;
    for (j, image) in images.chunks_exact(size).enumerate() {
        let offset = j * p;
        for_each_chunk_pair(col, kk * width, image, g.in_plane(), parallel, |block, src| {
            for ky in 0..g.kernel_h {
                let (rows, iy0) = g.valid_rows(ky);
                for kx in 0..g.kernel_w {
                    let (cols, ix0) = g.valid_columns(kx);
                    let row = &mut block[(ky * g.kernel_w + kx) * width + offset..][..p];
                    for (oy, dst) in row.chunks_exact_mut(g.out_w).enumerate() {
                        if !rows.contains(&oy) {
                            dst.fill(0.0);
                            continue;
                        }
                        let iy = iy0 + (oy - rows.start) * g.stride_h;
                        let src_row = &src[iy * g.in_w..(iy + 1) * g.in_w];
                        gather_padded(dst, cols.clone(), &src_row[ix0..], g.stride_w);
                    }
                }
            }
        });
    }
}

/// [`im2col`] through a [`SourceTable`], one row of `col` (a channel and kernel tap of every
/// image) at a time.
fn im2col_by_table(images: &[f32], g: &Geometry, col: &mut [f32], parallel: bool) {
    let (kk, p, plane) = (g.kernel_h * g.kernel_w, g.out_plane(), g.in_plane());
    let size = g.in_channels * plane;
    let width = images.len() / size * p;
    let sources = SourceTable::new(g);
    let channel = |(c, block): (usize, &mut [f32])| {
        for (row, table) in block.chunks_exact_mut(width).zip(sources.taps()) {
            for (dst, image) in row.chunks_exact_mut(p).zip(images.chunks_exact(size)) {
                let src = &image[c * plane..(c + 1) * plane];
                for (d, &at) in dst.iter_mut().zip(table) {
                    *d = src.get(at as usize).copied().unwrap_or(0.0);
                }
            }
        }
    };
    if parallel {
        col.par_chunks_mut(kk * width).enumerate().for_each(channel);
    } else {
        col.chunks_mut(kk * width).enumerate().for_each(channel);
    }
}

/// [`col2im`] of one image (the columns at `offset` of `col`, `[K, width]`, onto `x`,
/// `[C_in, H, W]`), output row by output row.
fn col2im_by_rows(col: &[f32], g: &Geometry, x: &mut [f32], width: usize, offset: usize, parallel: bool) {
    let (kk, p) = (g.kernel_h * g.kernel_w, g.out_plane());
    for_each_chunk_pair(x, g.in_plane(), col, kk * width, parallel, |dst, block| {
        for ky in 0..g.kernel_h {
            let (rows, iy0) = g.valid_rows(ky);
            for kx in 0..g.kernel_w {
                let (cols, ix0) = g.valid_columns(kx);
                let row = &block[(ky * g.kernel_w + kx) * width + offset..][..p];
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

/// [`col2im`] of one image (the columns at `offset` of `col`, `[K, width]`, onto `x`,
/// `[C_in, H, W]`) through `sources`.
fn col2im_by_table(
    col: &[f32],
    g: &Geometry,
    sources: &SourceTable,
    x: &mut [f32],
    width: usize,
    offset: usize,
    parallel: bool,
) {
    let (kk, p) = (g.kernel_h * g.kernel_w, g.out_plane());
    for_each_chunk_pair(x, g.in_plane(), col, kk * width, parallel, |dst, block| {
        for (tap, table) in sources.taps().enumerate() {
            let row = &block[tap * width + offset..][..p];
            for (&v, &at) in row.iter().zip(table) {
                if let Some(d) = dst.get_mut(at as usize) {
                    *d += v;
                }
            }
        }
    });
}

/// For every kernel tap `(ky, kx)` and output position, where in one input channel's plane
/// the window reads, or [`SourceTable::PADDING`] where it reads padding: the same for every
/// channel and image of a convolution.
struct SourceTable {
    /// `[kh·kw, H_out·W_out]`, taps in the column matrix's row order (`ky`, then `kx`).
    sources: Vec<u32>,
    plane: usize,
}

impl SourceTable {
    /// Past the end of every plane walked by table ([`by_table`] keeps them smaller), so a
    /// lookup there finds nothing.
    const PADDING: u32 = u32::MAX;

    fn new(g: &Geometry) -> Self {
        let mut sources = Vec::with_capacity(g.kernel_h * g.kernel_w * g.out_plane());
        for ky in 0..g.kernel_h {
            let (rows, iy0) = g.valid_rows(ky);
            for kx in 0..g.kernel_w {
                let (cols, ix0) = g.valid_columns(kx);
                for oy in 0..g.out_h {
                    for ox in 0..g.out_w {
                        let at = if rows.contains(&oy) && cols.contains(&ox) {
                            let iy = iy0 + (oy - rows.start) * g.stride_h;
                            let ix = ix0 + (ox - cols.start) * g.stride_w;
                            u32::try_from(iy * g.in_w + ix).unwrap_or(Self::PADDING)
                        } else {
                            Self::PADDING
                        };
                        sources.push(at);
                    }
                }
            }
        }
        SourceTable {
            sources,
            plane: g.out_plane(),
        }
    }

    /// One table of `H_out·W_out` entries per kernel tap.
    fn taps(&self) -> std::slice::ChunksExact<'_, u32> {
        self.sources.chunks_exact(self.plane)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `(N, C_in, H, W, kh, kw, stride_h, stride_w, pad_top, pad_left)`; the output size
    /// follows with bottom/right padding equal to top/left.
    const CASES: [[usize; 10]; 7] = [
        [3, 2, 12, 12, 3, 3, 2, 2, 1, 1],
        [2, 3, 5, 6, 3, 3, 1, 1, 1, 1],
        [4, 2, 7, 7, 3, 3, 2, 2, 1, 1],
        [2, 2, 9, 8, 5, 3, 1, 2, 2, 0],
        [1, 3, 40, 36, 3, 3, 2, 2, 1, 1],
        [2, 2, 20, 33, 7, 7, 1, 1, 3, 3],
        [2, 1, 6, 6, 1, 1, 2, 2, 0, 0],
    ];

    fn geometry(c: &[usize; 10]) -> Geometry {
        let out = |size: usize, k: usize, s: usize, pad: usize| (size + 2 * pad - k) / s + 1;
        Geometry {
            batch: c[0],
            in_channels: c[1],
            in_h: c[2],
            in_w: c[3],
            out_channels: 1,
            kernel_h: c[4],
            kernel_w: c[5],
            stride_h: c[6],
            stride_w: c[7],
            pad_top: c[8],
            pad_left: c[9],
            out_h: out(c[2], c[4], c[6], c[8]),
            out_w: out(c[3], c[5], c[7], c[9]),
        }
    }

    fn values(len: usize, seed: usize) -> Vec<f32> {
        (0..len)
            .map(|i| ((i * 7 + seed * 13) % 23) as f32 * 0.37 - 3.1)
            .collect()
    }

    fn same_bits(a: &[f32], b: &[f32]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Both walks, on narrow and wide outputs, strides 1 and 2, padded and not, one and several
    /// images: the same columns, and the same input gradients bit for bit.
    #[test]
    fn the_table_walk_equals_the_row_walk() {
        for case in &CASES {
            let g = geometry(case);
            let (size, p) = (g.in_channels * g.in_plane(), g.out_plane());
            let images = values(g.batch * size, 1);
            let width = g.batch * p;
            for parallel in [false, true] {
                let mut by_rows = vec![f32::NAN; g.k() * width];
                let mut by_table = vec![f32::NAN; g.k() * width];
                im2col_by_rows(&images, &g, &mut by_rows, parallel);
                im2col_by_table(&images, &g, &mut by_table, parallel);
                assert!(same_bits(&by_rows, &by_table), "im2col {case:?}");
                assert!(
                    by_rows.iter().all(|v| v.is_finite()),
                    "every column written {case:?}"
                );

                let col = values(g.k() * width, 2);
                for j in 0..g.batch {
                    let mut rows_x = values(size, 3);
                    let mut table_x = rows_x.clone();
                    col2im_by_rows(&col, &g, &mut rows_x, width, j * p, parallel);
                    col2im_by_table(
                        &col,
                        &g,
                        &SourceTable::new(&g),
                        &mut table_x,
                        width,
                        j * p,
                        parallel,
                    );
                    assert!(same_bits(&rows_x, &table_x), "col2im {case:?} image {j}");
                }
            }
        }
    }

    /// A hand-checked case: a 3×3 image, 2×2 kernel, stride 1, no padding.
    #[test]
    fn columns_of_a_small_image_by_hand() {
        let g = geometry(&[1, 1, 3, 3, 2, 2, 1, 1, 0, 0]);
        let image: Vec<f32> = (1..=9).map(|v| v as f32).collect();
        let mut col = vec![0.0; 4 * 4];
        im2col(&image, &g, &mut col, false);
        #[rustfmt::skip]
        let expected = [
            1.0, 2.0, 4.0, 5.0,
            2.0, 3.0, 5.0, 6.0,
            4.0, 5.0, 7.0, 8.0,
            5.0, 6.0, 8.0, 9.0,
        ];
        assert_eq!(col, expected);
        // The adjoint: each input element gathers as many ones as windows that read it.
        let mut x = vec![0.0; 9];
        col2im(&[1.0; 16], &g, &mut x, false);
        assert_eq!(x, [1.0, 2.0, 1.0, 2.0, 4.0, 2.0, 1.0, 2.0, 1.0]);
    }
}
