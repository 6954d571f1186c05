//! 2-D convolution as one hand-written operation on the Flex (CPU) backend: [`kernel`]'s im2col
//! and one batched gemm, wired into burn like [`crate::lstm`]'s recurrence and the BatchNorm.
//!
//! Why: burn-flex's generic convolution copies the input to channels-last serially, reorders
//! the weights, runs a gemm per 512-pixel tile and scatters each product back to NCHW element by
//! element; its backward passes go through transposed convolutions. Those passes, not the
//! multiply-adds, dominated the small CNN's time (`perf` on `vidloc bench --workload small`:
//! the gemm microkernels held ~35 % of the samples). Here the NCHW output comes straight out of
//! the gemm.
//!
//! [`conv2d`] runs the op for f32 tensors on Flex (plain or autodiff, dilation 1, no bias) —
//! groups 1 through [`kernel`], depthwise convolutions (groups `= C_in = C_out`, EfficientNet's)
//! through [`depthwise`] — and burn's `conv2d` for everything else (other devices, other group
//! counts), so models stay device-agnostic. With autodiff the op is one graph node whose backward
//! step registers `∂L/∂x` and `∂L/∂W`.

mod columns;
mod depthwise;
mod geometry;
mod kernel;

use burn::backend::Flex;
use burn::backend::flex::FlexTensor;
use burn::nn::BatchNorm;
use burn::tensor::module;
use burn::tensor::ops::ConvOptions;
use burn::tensor::{DType, Tensor};

use crate::batch_norm;
use crate::flex_buffers::{contiguous, f32s};
use crate::flex_op::{self, FlexOp};
use geometry::{Epilogue, Geometry, Kind, geometry};

/// `x: [N, C_in, H, W]`, `weight: [C_out, C_in / groups, kh, kw]` → `[N, C_out, H_out, W_out]`,
/// without bias; the Flex op where it applies, burn's `conv2d` elsewhere.
pub fn conv2d(x: Tensor<4>, weight: Tensor<4>, options: ConvOptions<2>) -> Tensor<4> {
    match flex_conv2d(&x, &weight, &options) {
        Some(y) => y,
        None => module::conv2d(x, weight, None, options),
    }
}

/// Convolutions followed by eval-mode BatchNorms (running statistics) and a clamp, on plain
/// Flex, in one pass: each BatchNorm's per-channel `scale` and `shift` and then
/// `clamp(·, low, high)` (ReLU: `0, ∞`; ReLU6: `0, 6`) are applied in the pass that writes the
/// product, so the weights are used as they are (no per-call rescaled copy). Several
/// `(weight, bn)` pairs reading the same input run as one convolution with their output channels
/// stacked in order.
///
/// - `x`: `[N, C_in, H, W]`; each weight `[C_out_i, C_in, kh, kw]`
/// - returns `[N, Σ C_out_i, H_out, W_out]`, or `None` off plain Flex (then run the layers one by one)
pub fn conv_bn_eval(
    x: &Tensor<4>,
    layers: &[(Tensor<4>, &BatchNorm)],
    options: &ConvOptions<2>,
    (low, high): (f32, f32),
) -> Option<Tensor<4>> {
    // A model on the autodiff device trains (its weights need gradients) even when the batch
    // itself came in untracked.
    let tracked = x.device().is_autodiff() || layers.iter().any(|(w, _)| w.device().is_autodiff());
    if tracked || x.dtype() != DType::F32 {
        return None;
    }
    let [batch, c_in, h, w] = x.dims();
    let x = x.clone().try_into_primitive::<Flex>().ok()?;
    let (mut weights, mut scale, mut shift) = (Vec::with_capacity(layers.len()), Vec::new(), Vec::new());
    let mut kernel_shape = None;
    for (weight, bn) in layers {
        let [c_out, w_in, kh, kw] = weight.dims();
        if weight.dtype() != DType::F32 || *kernel_shape.get_or_insert((w_in, kh, kw)) != (w_in, kh, kw) {
            return None;
        }
        let (layer_scale, layer_shift) = batch_norm::eval_affine(bn)?;
        if layer_scale.len() != c_out {
            return None;
        }
        weights.push(contiguous(&weight.clone().try_into_primitive::<Flex>().ok()?));
        scale.extend(layer_scale);
        shift.extend(layer_shift);
    }
    let (w_in, kh, kw) = kernel_shape?;
    let (g, kind) = geometry([batch, c_in, h, w], [scale.len(), w_in, kh, kw], options)?;
    let epilogue = Epilogue {
        scale,
        shift,
        low,
        high,
    };
    let y = match (kind, weights.as_slice()) {
        (Kind::Dense, [one]) => kernel::forward_values(&x, f32s(one), &g, Some(&epilogue)),
        (Kind::Dense, stacked) => {
            let values: Vec<f32> = stacked.iter().flat_map(|w| f32s(w).iter().copied()).collect();
            kernel::forward_values(&x, &values, &g, Some(&epilogue))
        }
        (Kind::Depthwise, [one]) => depthwise::forward(&x, f32s(one), &g, Some(&epilogue)),
        // Depthwise layers reading one input cannot be stacked into one convolution.
        (Kind::Depthwise, _) => return None,
    };
    Some(Tensor::from_primitive::<Flex>(y))
}

/// The Flex op, or `None` where it does not apply.
fn flex_conv2d(x: &Tensor<4>, weight: &Tensor<4>, options: &ConvOptions<2>) -> Option<Tensor<4>> {
    let (geometry, kind) = geometry(x.dims(), weight.dims(), options)?;
    flex_op::apply(&Conv2d { geometry, kind }, &(x, weight)).map(|(y, ())| y)
}

/// The convolution of one geometry, through the kernel `kind` names: parents are `[x, weight]`.
#[derive(Debug, Clone, Copy)]
struct Conv2d {
    geometry: Geometry,
    kind: Kind,
}

/// What the backward step needs: the forward inputs (shared buffers, not copies).
struct Tape {
    x: FlexTensor,
    weight: FlexTensor,
    op: Conv2d,
}

impl FlexOp<2> for Conv2d {
    type Tape = Tape;
    type Extra = ();

    fn forward(&self, [x, weight]: [&FlexTensor; 2], keep_tape: bool) -> (FlexTensor, Option<Tape>, ()) {
        let g = &self.geometry;
        let output = match self.kind {
            Kind::Dense => kernel::forward(x, weight, g),
            Kind::Depthwise => depthwise::forward(x, f32s(&contiguous(weight)), g, None),
        };
        let tape = keep_tape.then(|| Tape {
            x: x.clone(),
            weight: weight.clone(),
            op: *self,
        });
        (output, tape, ())
    }

    fn backward(tape: &Tape, grad_output: &FlexTensor, [x, weight]: [bool; 2]) -> [Option<FlexTensor>; 2] {
        let g = &tape.op.geometry;
        let weight_grad = weight.then(|| match tape.op.kind {
            Kind::Dense => kernel::weight_grad(&tape.x, grad_output, g),
            Kind::Depthwise => depthwise::weight_grad(&tape.x, grad_output, g),
        });
        let input_grad = x.then(|| match tape.op.kind {
            Kind::Dense => kernel::input_grad(&tape.weight, grad_output, g),
            Kind::Depthwise => depthwise::input_grad(&tape.weight, grad_output, g),
        });
        [input_grad, weight_grad]
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::{Device, Distribution, Tolerance};

    use super::*;

    /// `(input [N, C, H, W], weight [Co, C, kh, kw], stride, padding ((top, bottom), (left, right)))`
    type Case = ([usize; 4], [usize; 4], [usize; 2], [(usize, usize); 2]);

    /// Batches of 3, 5 and 6 with small planes run grouped products (see `kernel::plan`), with an
    /// uneven last group; batch 1 runs the threaded single-image path. Outputs narrower than 16
    /// columns build their column matrices by table, the last two cases (18 and 20 wide) row by
    /// row (see `columns`).
    const CASES: [Case; 12] = [
        ([5, 3, 4, 4], [4, 3, 3, 3], [1, 1], [(1, 1), (1, 1)]),
        ([6, 4, 3, 3], [5, 4, 1, 1], [1, 1], [(0, 0), (0, 0)]),
        ([2, 3, 9, 8], [4, 3, 3, 3], [1, 1], [(1, 1), (1, 1)]),
        ([2, 3, 9, 8], [4, 3, 3, 3], [2, 2], [(1, 1), (1, 1)]),
        ([1, 5, 7, 7], [6, 5, 1, 1], [1, 1], [(0, 0), (0, 0)]),
        ([3, 4, 6, 5], [2, 4, 1, 1], [2, 2], [(0, 0), (0, 0)]),
        ([1, 3, 16, 13], [5, 3, 7, 7], [2, 2], [(3, 3), (3, 3)]),
        ([2, 2, 8, 9], [3, 2, 3, 3], [2, 1], [(0, 1), (1, 0)]),
        ([2, 3, 5, 6], [2, 3, 5, 3], [1, 2], [(2, 2), (0, 1)]),
        ([1, 2, 3, 3], [2, 2, 3, 3], [1, 1], [(0, 0), (0, 0)]),
        ([2, 3, 20, 18], [4, 3, 3, 3], [1, 1], [(1, 1), (1, 1)]),
        ([1, 2, 34, 40], [3, 2, 3, 3], [2, 2], [(1, 1), (1, 1)]),
    ];

    /// Depthwise cases (weight `[C, 1, kh, kw]`): EfficientNet's 3×3 and 5×5 kernels at strides 1
    /// and 2 with TF "SAME" padding (asymmetric at stride 2), rows narrower and wider than one
    /// 32-wide run of register lanes, a non-square kernel with unequal strides, and a 1×1
    /// stride-2 kernel (stride phases no tap reads).
    const DEPTHWISE_CASES: [Case; 8] = [
        ([2, 3, 9, 8], [3, 1, 3, 3], [1, 1], [(1, 1), (1, 1)]),
        ([1, 4, 7, 7], [4, 1, 5, 5], [1, 1], [(2, 2), (2, 2)]),
        ([3, 2, 12, 11], [2, 1, 3, 3], [2, 2], [(0, 1), (1, 1)]),
        ([1, 3, 14, 14], [3, 1, 5, 5], [2, 2], [(1, 2), (1, 2)]),
        ([2, 2, 5, 37], [2, 1, 3, 3], [1, 1], [(1, 1), (1, 1)]),
        ([1, 2, 4, 4], [2, 1, 3, 5], [2, 1], [(0, 0), (2, 2)]),
        ([2, 3, 6, 7], [3, 1, 1, 1], [2, 2], [(0, 0), (0, 0)]),
        ([1, 5, 3, 3], [5, 1, 3, 3], [1, 1], [(0, 0), (0, 0)]),
    ];

    /// Every case above, dense and depthwise.
    fn all_cases() -> impl Iterator<Item = &'static Case> {
        CASES.iter().chain(&DEPTHWISE_CASES)
    }

    fn random<const D: usize>(shape: [usize; D], device: &Device) -> Tensor<D> {
        Tensor::random(shape, Distribution::Normal(0.0, 1.0), device)
    }

    /// The case's options; groups `C_in / (weight's C_in)`: 1 dense, `C` depthwise.
    fn options(case: &Case) -> ConvOptions<2> {
        ConvOptions::new_with_padding(case.2, case.3, [1, 1], case.0[1] / case.1[1])
    }

    #[test]
    fn forward_matches_burns_convolution() {
        let device = Device::flex();
        device.seed(3);
        for case in all_cases() {
            let (x, w) = (random(case.0, &device), random(case.1, &device));
            let ours = flex_conv2d(&x, &w, &options(case)).expect("the op applies");
            let reference = module::conv2d(x, w, None, options(case));
            assert_eq!(ours.dims(), reference.dims(), "{case:?}");
            ours.into_data()
                .assert_approx_eq::<f32>(&reference.into_data(), Tolerance::absolute(1e-4));
        }
    }

    #[test]
    fn gradients_match_burns_convolution() {
        let device = Device::flex().autodiff();
        device.seed(5);
        for case in all_cases() {
            let (x, w) = (random(case.0, &device), random(case.1, &device));
            let run = |ours: bool| {
                let (x, w) = (
                    x.clone().detach().require_grad(),
                    w.clone().detach().require_grad(),
                );
                let y = if ours {
                    flex_conv2d(&x, &w, &options(case)).expect("the op applies")
                } else {
                    module::conv2d(x.clone(), w.clone(), None, options(case))
                };
                // A non-uniform upstream gradient, so misplaced gradient elements show.
                let upstream = Tensor::arange(0..y.shape().num_elements() as i64, &device)
                    .float()
                    .reshape(y.dims())
                    .cos();
                let grads = (y * upstream).sum().backward();
                let gx = x.grad(&grads).expect("input gradient").into_data();
                let gw = w.grad(&grads).expect("weight gradient").into_data();
                (gx, gw)
            };
            let (ours, reference) = (run(true), run(false));
            ours.0
                .assert_approx_eq::<f32>(&reference.0, Tolerance::absolute(1e-4));
            ours.1
                .assert_approx_eq::<f32>(&reference.1, Tolerance::absolute(1e-3));
        }
    }

    /// A plain input into a model on the autodiff device (what `vidloc bench` once fed the first
    /// layer) still runs the op and still gives the weight its gradient.
    #[test]
    fn a_plain_input_with_tracked_weights_runs_the_op() {
        let (plain, tracked) = (Device::flex(), Device::flex().autodiff());
        let case = &CASES[1];
        let x = random(case.0, &plain);
        let w = random(case.1, &tracked).require_grad();
        let y = flex_conv2d(&x, &w, &options(case)).expect("the op applies");
        let grads = y.sum().backward();
        let ours = w.grad(&grads).expect("weight gradient").into_data();
        let x_tracked = Tensor::<4>::from_data(x.into_data(), &tracked);
        let reference = module::conv2d(x_tracked, w.clone(), None, options(case))
            .sum()
            .backward();
        let reference = w.grad(&reference).expect("weight gradient").into_data();
        ours.assert_approx_eq::<f32>(&reference, Tolerance::absolute(1e-3));
    }

    /// Two convolutions with eval-mode BatchNorms (non-trivial running statistics) folded into
    /// one stacked op equal burn's convolution, BatchNorm and clamp layer by layer.
    #[test]
    fn folded_batch_norms_match_convolution_then_batch_norm() {
        use burn::module::Param;
        use burn::nn::BatchNormConfig;

        let device = Device::flex();
        device.seed(9);
        let case = &CASES[2 + 3]; // 7×7 stride 2, padding 3
        let x = random(case.0, &device);
        let bn_of = |channels: usize| {
            let mut bn = BatchNormConfig::new(channels).with_epsilon(1e-3).init(&device);
            bn.gamma = Param::from_tensor(random([channels], &device).add_scalar(1.5));
            bn.beta = Param::from_tensor(random([channels], &device));
            bn.running_mean.update(random([channels], &device));
            bn.running_var
                .update(random([channels], &device).abs().add_scalar(0.2));
            bn
        };
        let [c_out, c_in, kh, kw] = case.1;
        let weights = [
            random([c_out, c_in, kh, kw], &device),
            random([3, c_in, kh, kw], &device),
        ];
        let bns = [bn_of(c_out), bn_of(3)];
        let layers = [(weights[0].clone(), &bns[0]), (weights[1].clone(), &bns[1])];
        let ours = conv_bn_eval(&x, &layers, &options(case), (0.0, 6.0)).expect("plain Flex");
        let reference = Tensor::cat(
            (0..2)
                .map(|i| {
                    let y = module::conv2d(x.clone(), weights[i].clone(), None, options(case));
                    bns[i].forward(y).clamp(0.0, 6.0)
                })
                .collect(),
            1,
        );
        ours.into_data()
            .assert_approx_eq::<f32>(&reference.into_data(), Tolerance::absolute(1e-4));
        let tracked = Tensor::<4>::ones([1, c_in, 8, 8], &Device::flex().autodiff());
        assert!(conv_bn_eval(&tracked, &layers, &options(case), (0.0, 6.0)).is_none());
        let trained = [(weights[0].clone().autodiff().require_grad(), &bns[0])];
        assert!(conv_bn_eval(&x, &trained, &options(case), (0.0, 6.0)).is_none());
    }

    /// A depthwise convolution with its eval-mode BatchNorm and ReLU6 in the output pass equals
    /// burn's grouped convolution, BatchNorm and clamp; two depthwise layers cannot be stacked.
    #[test]
    fn folded_batch_norm_matches_after_a_depthwise_convolution() {
        use burn::nn::BatchNormConfig;

        let device = Device::flex();
        device.seed(13);
        for case in &DEPTHWISE_CASES {
            let (x, w) = (random(case.0, &device), random(case.1, &device));
            let channels = case.0[1];
            let bn = BatchNormConfig::new(channels).with_epsilon(1e-3).init(&device);
            bn.running_mean.update(random([channels], &device));
            bn.running_var
                .update(random([channels], &device).abs().add_scalar(0.2));
            let ours = conv_bn_eval(&x, &[(w.clone(), &bn)], &options(case), (0.0, 6.0)).expect("plain Flex");
            let y = module::conv2d(x.clone(), w.clone(), None, options(case));
            let reference = bn.forward(y).clamp(0.0, 6.0);
            ours.into_data()
                .assert_approx_eq::<f32>(&reference.into_data(), Tolerance::absolute(1e-4));
            let stacked = [(w.clone(), &bn), (w, &bn)];
            assert!(conv_bn_eval(&x, &stacked, &options(case), (0.0, 6.0)).is_none());
        }
    }

    #[test]
    fn grouped_and_dilated_convolutions_fall_back() {
        let device = Device::flex();
        let x = Tensor::<4>::ones([1, 4, 5, 5], &device);
        let two_groups = ConvOptions::new([1, 1], [1, 1], [1, 1], 2);
        assert!(flex_conv2d(&x, &Tensor::ones([4, 2, 3, 3], &device), &two_groups).is_none());
        // A channel multiplier (two outputs per input channel) is not the depthwise kernel's case.
        let multiplier = ConvOptions::new([1, 1], [1, 1], [1, 1], 4);
        assert!(flex_conv2d(&x, &Tensor::ones([8, 1, 3, 3], &device), &multiplier).is_none());
        let dilated = ConvOptions::new([1, 1], [1, 1], [2, 2], 1);
        assert!(flex_conv2d(&x, &Tensor::ones([2, 4, 3, 3], &device), &dilated).is_none());
        // The public entry point still answers, through burn.
        assert_eq!(
            conv2d(x, Tensor::ones([4, 2, 3, 3], &device), two_groups).dims(),
            [1, 4, 5, 5]
        );
    }
}
