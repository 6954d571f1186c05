//! 2-D max-pooling as one hand-written operation on the Flex (CPU) backend ([`kernel`]), wired
//! into burn like the convolution and the BatchNorm.
//!
//! Why: burn-flex pools through its 3-D path with a scalar loop per output that tracks an `i64`
//! index and tests for NaN, and autodiff keeps a full-size index tensor for the backward scatter.
//! In a single-thread GoogLeNet forward pass that loop held about a third of the samples under
//! `perf`, more than all the convolutions' gemm. Here forward is two vectorised passes of maxima
//! and backward recomputes each window's argmax from the saved input and output.
//!
//! [`max_pool2d`] runs the op for f32 tensors on Flex (plain or autodiff) with dilation 1 and
//! symmetric padding, and burn's `MaxPool2d` for everything else. One documented difference: a
//! NaN inside a window does not win the maximum here (it does in PyTorch and burn).

mod kernel;

use burn::backend::flex::FlexTensor;
use burn::nn::PaddingConfig2d;
use burn::nn::pool::MaxPool2d;
use burn::tensor::Tensor;

use crate::flex_op::{self, FlexOp};
use kernel::Geometry;

/// `pool` applied to `x: [N, C, H, W]` → `[N, C, H_out, W_out]`: the Flex op where it applies,
/// burn's `MaxPool2d::forward` elsewhere.
pub fn max_pool2d(pool: &MaxPool2d, x: Tensor<4>) -> Tensor<4> {
    match geometry(pool, x.dims()).and_then(|g| flex_max_pool2d(&x, &g)) {
        Some(y) => y,
        None => pool.forward(x),
    }
}

fn flex_max_pool2d(x: &Tensor<4>, g: &Geometry) -> Option<Tensor<4>> {
    flex_op::apply(&MaxPool(*g), &(x,)).map(|(y, ())| y)
}

/// The kernel's shapes (output size as burn-flex and PyTorch compute it, ceil mode included),
/// or `None` for a configuration the op does not cover.
fn geometry(pool: &MaxPool2d, [batch, channels, in_h, in_w]: [usize; 4]) -> Option<Geometry> {
    let (pad_h, pad_w) = match pool.padding {
        PaddingConfig2d::Valid => (0, 0),
        PaddingConfig2d::Explicit(top, left, bottom, right) if top == bottom && left == right => (top, left),
        _ => return None,
    };
    let [kernel_h, kernel_w] = pool.kernel_size;
    let [stride_h, stride_w] = pool.stride;
    let sizes = [
        batch, channels, in_h, in_w, kernel_h, kernel_w, stride_h, stride_w,
    ];
    if pool.dilation != [1, 1] || sizes.contains(&0) || pad_h >= kernel_h || pad_w >= kernel_w {
        return None;
    }
    let out_h = output_size(in_h, kernel_h, pad_h, stride_h, pool.ceil_mode)?;
    let out_w = output_size(in_w, kernel_w, pad_w, stride_w, pool.ceil_mode)?;
    Some(Geometry {
        planes: batch * channels,
        channels,
        in_h,
        in_w,
        kernel_h,
        kernel_w,
        stride_h,
        stride_w,
        pad_h,
        pad_w,
        out_h,
        out_w,
    })
}

/// PyTorch's pooled length; in ceil mode the last window must start inside the input or its
/// left padding.
fn output_size(input: usize, kernel: usize, pad: usize, stride: usize, ceil_mode: bool) -> Option<usize> {
    let span = (input + 2 * pad).checked_sub(kernel)?;
    if !ceil_mode {
        return Some(span / stride + 1);
    }
    let out = span.div_ceil(stride) + 1;
    Some(if (out - 1) * stride >= input + pad {
        out - 1
    } else {
        out
    })
}

/// The op: [`kernel`]'s passes for one geometry.
struct MaxPool(Geometry);

/// The forward input and output (shared buffers, not copies).
struct Tape {
    x: FlexTensor,
    output: FlexTensor,
    geometry: Geometry,
}

impl FlexOp<1> for MaxPool {
    type Tape = Tape;
    type Extra = ();

    fn forward(&self, [x]: [&FlexTensor; 1], keep_tape: bool) -> (FlexTensor, Option<Tape>, ()) {
        let output = kernel::forward(x, &self.0);
        let tape = keep_tape.then(|| Tape {
            x: x.clone(),
            output: output.clone(),
            geometry: self.0,
        });
        (output, tape, ())
    }

    fn backward(tape: &Tape, grad_output: &FlexTensor, [x]: [bool; 1]) -> [Option<FlexTensor>; 1] {
        [x.then(|| kernel::backward(&tape.x, &tape.output, grad_output, &tape.geometry))]
    }
}

#[cfg(test)]
mod tests {
    use burn::nn::pool::MaxPool2dConfig;
    use burn::tensor::{Device, Distribution, Tolerance};

    use super::*;

    /// `(input, kernel, stride, padding, ceil mode)`: GoogLeNet's three pools and odd shapes.
    const CASES: [([usize; 4], usize, usize, usize, bool); 7] = [
        ([2, 3, 15, 15], 3, 2, 0, true),
        ([1, 4, 14, 13], 3, 2, 0, true),
        ([2, 2, 7, 8], 3, 1, 1, true),
        ([1, 3, 7, 7], 2, 2, 0, true),
        ([2, 2, 9, 6], 3, 2, 1, false),
        ([1, 1, 5, 5], 3, 3, 0, true),
        ([1, 2, 4, 6], 2, 1, 0, false),
    ];

    fn pool(kernel: usize, stride: usize, pad: usize, ceil: bool) -> MaxPool2d {
        MaxPool2dConfig::new([kernel, kernel])
            .with_strides([stride, stride])
            .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
            .with_ceil_mode(ceil)
            .init()
    }

    #[test]
    fn forward_and_gradient_match_burns_max_pool() {
        let device = Device::flex().autodiff();
        device.seed(11);
        for (shape, k, s, p, ceil) in CASES {
            let layer = pool(k, s, p, ceil);
            let x = Tensor::<4>::random(shape, Distribution::Normal(0.0, 1.0), &device);
            let run = |ours: bool| {
                let x = x.clone().detach().require_grad();
                let y = if ours {
                    let g = geometry(&layer, shape).expect("covered");
                    flex_max_pool2d(&x, &g).expect("the op applies")
                } else {
                    layer.forward(x.clone())
                };
                let upstream = Tensor::arange(0..y.shape().num_elements() as i64, &device)
                    .float()
                    .reshape(y.dims())
                    .sin();
                let out = y.clone().into_data();
                let grads = (y * upstream).sum().backward();
                (out, x.grad(&grads).expect("input gradient").into_data())
            };
            let (ours, reference) = (run(true), run(false));
            assert_eq!(
                ours.0.shape(),
                reference.0.shape(),
                "{shape:?} k{k} s{s} p{p} ceil {ceil}"
            );
            ours.0
                .assert_approx_eq::<f32>(&reference.0, Tolerance::absolute(1e-6));
            ours.1
                .assert_approx_eq::<f32>(&reference.1, Tolerance::absolute(1e-5));
        }
    }

    #[test]
    fn plain_forward_matches_and_other_configurations_fall_back() {
        let device = Device::flex();
        let layer = pool(3, 2, 0, true);
        let x = Tensor::<4>::random([1, 2, 9, 9], Distribution::Normal(0.0, 1.0), &device);
        max_pool2d(&layer, x.clone())
            .into_data()
            .assert_approx_eq::<f32>(&layer.forward(x).into_data(), Tolerance::absolute(1e-6));
        let same = MaxPool2dConfig::new([3, 3])
            .with_padding(PaddingConfig2d::Same)
            .init();
        assert!(geometry(&same, [1, 1, 8, 8]).is_none());
        let dilated = MaxPool2dConfig::new([3, 3]).with_dilation([2, 2]).init();
        assert!(geometry(&dilated, [1, 1, 8, 8]).is_none());
    }
}
