//! Sliding-window index arithmetic shared by the convolution and max-pool kernels: which
//! outputs of a strided window read a given kernel offset inside the image, and strided copies.

use std::ops::Range;

/// Outputs `o` in `0..out_len` with `o·stride + offset` in `0..in_len`, and that first input index.
pub fn valid_range(offset: isize, stride: usize, in_len: usize, out_len: usize) -> (Range<usize>, usize) {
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
    if first >= end {
        return (0..0, 0);
    }
    let first_input = (first as isize * stride_i + offset) as usize;
    (first..end, first_input)
}

/// `dst[j] = src[j·stride]` for every `j`. Strides 1 and 2 (nearly every convolution here) get
/// loops the compiler vectorises; `perf` showed the generic strided iterator as the hottest
/// function of the small CNN's training step.
#[inline(always)]
pub fn gather(dst: &mut [f32], src: &[f32], stride: usize) {
    match (stride, dst.split_last_mut()) {
        (_, None) => {}
        (1, _) => dst.copy_from_slice(&src[..dst.len()]),
        (2, Some((last, body))) => {
            // Fixed-size blocks: the compiler turns each into a few permutes.
            let done = body.len() / 16 * 16;
            for (d, s) in body[..done].chunks_exact_mut(16).zip(src.chunks_exact(32)) {
                for i in 0..16 {
                    d[i] = s[2 * i];
                }
            }
            for (j, d) in body[done..].iter_mut().enumerate() {
                *d = src[2 * (done + j)];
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

/// One padded row: `dst[cols]` gathered from `src` ([`gather`] with `stride`), every entry
/// outside `cols` (padding) zero.
#[inline(always)]
pub fn gather_padded(dst: &mut [f32], cols: std::ops::Range<usize>, src: &[f32], stride: usize) {
    let (left, rest) = dst.split_at_mut(cols.start);
    let (middle, right) = rest.split_at_mut(cols.len());
    left.fill(0.0);
    right.fill(0.0);
    gather(middle, src, stride);
}

/// `dst[j·stride] += src[j]` for every `j`: the adjoint of [`gather`].
#[inline(always)]
pub fn scatter_add(dst: &mut [f32], src: &[f32], stride: usize) {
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

/// `dst[j] = max(dst[j], src[j·stride])` for every `j` (NaN never wins: `>` is false for it).
#[inline(always)]
pub fn max_gather(dst: &mut [f32], src: &[f32], stride: usize) {
    // A select, not a conditional store: it compiles to `maxps` (which also lets NaN lose).
    let keep_max = |d: &mut f32, v: f32| *d = if v > *d { v } else { *d };
    match (stride, dst.split_last_mut()) {
        (_, None) => {}
        (1, _) => dst.iter_mut().zip(src).for_each(|(d, &v)| keep_max(d, v)),
        (2, Some((last, body))) => {
            for (d, pair) in body.iter_mut().zip(src.chunks_exact(2)) {
                keep_max(d, pair[0]);
            }
            keep_max(last, src[2 * body.len()]);
        }
        (_, Some(_)) => {
            for (j, d) in dst.iter_mut().enumerate() {
                keep_max(d, src[j * stride]);
            }
        }
    }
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
                        if expected.is_empty() {
                            assert_eq!(first, 0, "an empty range starts at input 0");
                        }
                        if let Some(&o) = expected.first() {
                            assert_eq!(first as isize, o as isize * stride as isize + offset);
                        }
                    }
                }
            }
        }
    }
}
