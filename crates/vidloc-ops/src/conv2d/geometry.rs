//! The shapes of one 2-D convolution and the per-channel output pass, shared by the dense
//! ([`super::kernel`]) and depthwise ([`super::depthwise`]) kernels, and the check of burn's
//! convolution options that decides which kernel (if any) covers a call.

use burn::tensor::ops::ConvOptions;

use crate::simd;
use crate::window::valid_range;

/// Shapes of one 2-D convolution (dilation 1). A depthwise one ([`Kind::Depthwise`]) has
/// `in_channels == out_channels`, one `kh × kw` kernel per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Geometry {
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

    pub fn in_plane(&self) -> usize {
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

    /// The output columns `ox` whose input column `ox·stride + kx − pad_left` lies inside the
    /// image, as a half-open range, and the input column of its first element.
    pub fn valid_columns(&self, kx: usize) -> (std::ops::Range<usize>, usize) {
        let offset = kx as isize - self.pad_left as isize;
        valid_range(offset, self.stride_w, self.in_w, self.out_w)
    }

    pub fn valid_rows(&self, ky: usize) -> (std::ops::Range<usize>, usize) {
        let offset = ky as isize - self.pad_top as isize;
        valid_range(offset, self.stride_h, self.in_h, self.out_h)
    }
}

/// What runs on each output channel right after its product, while the block is in cache:
/// `y = clamp(y·scale[c] + shift[c], low, high)` (an eval-mode BatchNorm and its ReLU / ReLU6).
#[derive(Clone, Debug)]
pub struct Epilogue {
    pub scale: Vec<f32>,
    pub shift: Vec<f32>,
    pub low: f32,
    pub high: f32,
}

impl Epilogue {
    /// Applies to one image's `[C_out, P]` block, or to its channels from `first_channel` on.
    pub fn apply(&self, block: &mut [f32], p: usize, first_channel: usize) {
        let coefficients = self.scale[first_channel..]
            .iter()
            .zip(&self.shift[first_channel..]);
        for (plane, (&a, &b)) in block.chunks_exact_mut(p).zip(coefficients) {
            affine_clamp_in_place(plane, a, b, self.low, self.high);
        }
    }
}
simd::multiversion! {
    /// `v = clamp(v·scale + shift, low, high)` for every `v` of `plane`.
    fn affine_clamp_in_place(plane: &mut [f32], scale: f32, shift: f32, low: f32, high: f32) {
        for v in plane {
            *v = (*v * scale + shift).max(low).min(high);
        }
    }
}

/// Which kernel covers a convolution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Groups 1: every output channel reads every input channel ([`super::kernel`]).
    Dense,
    /// Groups `= C_in = C_out`, weight `[C, 1, kh, kw]`: each channel convolved with its own
    /// kernel ([`super::depthwise`]; EfficientNet's MBConv blocks).
    Depthwise,
}

/// The kernels' shapes and which kernel applies, or `None` for what neither covers (other group
/// counts, dilation), an empty tensor or a mismatch burn should report.
///
/// - `x`: `[N, C_in, H, W]`; `w`: `[C_out, C_in / groups, kh, kw]`
pub fn geometry(x: [usize; 4], w: [usize; 4], options: &ConvOptions<2>) -> Option<(Geometry, Kind)> {
    let [batch, in_channels, in_h, in_w] = x;
    let [out_channels, w_in, kernel_h, kernel_w] = w;
    let kind = if options.groups == 1 && w_in == in_channels {
        Kind::Dense
    } else if options.groups == in_channels && out_channels == in_channels && w_in == 1 {
        Kind::Depthwise
    } else {
        return None;
    };
    let [(pad_top, pad_bottom), (pad_left, pad_right)] = options.padding;
    let [stride_h, stride_w] = options.stride;
    if options.dilation != [1, 1] || stride_h == 0 || stride_w == 0 {
        return None;
    }
    let padded_h = (in_h + pad_top + pad_bottom).checked_sub(kernel_h)?;
    let padded_w = (in_w + pad_left + pad_right).checked_sub(kernel_w)?;
    let g = Geometry {
        batch,
        in_channels,
        in_h,
        in_w,
        out_channels,
        kernel_h,
        kernel_w,
        stride_h,
        stride_w,
        pad_top,
        pad_left,
        out_h: padded_h / stride_h + 1,
        out_w: padded_w / stride_w + 1,
    };
    let sizes = [batch, in_channels, in_h, in_w, out_channels, kernel_h, kernel_w];
    (sizes.iter().all(|&s| s > 0)).then_some((g, kind))
}
