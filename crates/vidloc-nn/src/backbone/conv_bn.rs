//! Convolution → BatchNorm → activation, the unit all three backbones are built from
//! (torchvision's `BasicConv2d`, lukemelas' conv/bn pairs). One type so that weight loading,
//! parity and the depth-channel adaptation are written once.

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{BatchNorm, BatchNormConfig, PaddingConfig2d};
use burn::tensor::activation::{relu, relu6};
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Tensor};

use vidloc_ops::batch_norm;
use vidloc_ops::conv2d::{conv_bn_eval, conv2d};

/// The nonlinearity applied after the BatchNorm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activation {
    /// `max(x, 0)` (torchvision GoogLeNet, the small CNN).
    Relu,
    /// `min(max(x, 0), 6)` (EfficientNet-Lite).
    Relu6,
    /// No nonlinearity (EfficientNet's linear projection).
    Identity,
}

impl Activation {
    /// The activation as `clamp(·, low, high)`.
    pub(crate) fn clamp(self) -> (f32, f32) {
        match self {
            Activation::Relu => (0.0, f32::INFINITY),
            Activation::Relu6 => (0.0, 6.0),
            Activation::Identity => (f32::NEG_INFINITY, f32::INFINITY),
        }
    }
}

/// How a [`ConvBn`] is shaped; converted to burn configs by [`ConvBnSpec::init`].
#[derive(Clone, Debug)]
pub struct ConvBnSpec {
    pub in_channels: usize,
    pub out_channels: usize,
    pub kernel: usize,
    pub stride: usize,
    pub padding: PaddingConfig2d,
    /// `in_channels` for a depthwise convolution, 1 otherwise.
    pub groups: usize,
    pub bn_epsilon: f64,
    pub bn_momentum: f64,
    pub activation: Activation,
}

impl ConvBnSpec {
    /// A torchvision `BasicConv2d`: symmetric zero padding, BatchNorm eps 1e-3, momentum 0.1, ReLU.
    pub fn basic(in_channels: usize, out_channels: usize, kernel: usize, stride: usize, pad: usize) -> Self {
        ConvBnSpec {
            in_channels,
            out_channels,
            kernel,
            stride,
            padding: PaddingConfig2d::Explicit(pad, pad, pad, pad),
            groups: 1,
            bn_epsilon: 1e-3,
            bn_momentum: 0.1,
            activation: Activation::Relu,
        }
    }

    pub fn init(&self, device: &Device) -> ConvBn {
        let conv = Conv2dConfig::new([self.in_channels, self.out_channels], [self.kernel, self.kernel])
            .with_stride([self.stride, self.stride])
            .with_padding(self.padding.clone())
            .with_groups(self.groups)
            .with_bias(false)
            .init(device);
        let bn = BatchNormConfig::new(self.out_channels)
            .with_epsilon(self.bn_epsilon)
            .with_momentum(self.bn_momentum)
            .init(device);
        ConvBn {
            conv,
            bn,
            activation: self.activation,
        }
    }
}

/// A bias-free convolution followed by BatchNorm and an activation. BatchNorm uses batch
/// statistics when the input lives on an autodiff device (training), running statistics otherwise.
#[derive(Module, Debug)]
pub struct ConvBn {
    pub(crate) conv: Conv2d,
    pub(crate) bn: BatchNorm,
    #[module(skip)]
    pub(crate) activation: Activation,
}

impl ConvBn {
    /// `x: [batch, in_channels, h, w]` → `[batch, out_channels, h', w']`. On plain Flex (inference)
    /// the BatchNorm and activation run in the convolution's output pass ([`conv_bn_eval`]).
    pub fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        if self.conv.bias.is_some() {
            return self.normalize(self.conv.forward(x));
        }
        let [_, _, h, w] = x.dims();
        let options = conv_options(&self.conv, h, w);
        let layer = [(self.conv.weight.val(), &self.bn)];
        if let Some(y) = conv_bn_eval(&x, &layer, &options, self.activation.clamp()) {
            return y;
        }
        self.normalize(conv2d(x, self.conv.weight.val(), options))
    }

    /// The BatchNorm and activation half of [`forward`](Self::forward), for a caller that ran the
    /// convolution itself (fused with others sharing the same input). On Flex this is one fused
    /// op ([`batch_norm`]), the activation included as a clamp; elsewhere burn's `BatchNorm` and
    /// activation.
    ///
    /// `conv_output: [batch, out_channels, h, w]` → same shape.
    pub fn normalize(&self, conv_output: Tensor<4>) -> Tensor<4> {
        if let Some(y) = batch_norm::forward(&self.bn, &conv_output, self.activation.clamp()) {
            return y;
        }
        self.activate(self.bn.forward(conv_output))
    }

    /// burn's activation after burn's `BatchNorm`, the path every non-Flex device takes.
    fn activate(&self, y: Tensor<4>) -> Tensor<4> {
        match self.activation {
            Activation::Relu => relu(y),
            Activation::Relu6 => relu6(y),
            Activation::Identity => y,
        }
    }

    pub fn out_channels(&self) -> usize {
        self.conv.weight.lazy_shape().dims::<4>()[0]
    }
}

/// The options burn's `Conv2d::forward` would pass for an `h × w` input (its padding helper is
/// crate-private, so `Same` is worked out here exactly as burn does).
fn conv_options(conv: &Conv2d, h: usize, w: usize) -> ConvOptions<2> {
    let same = |kernel: usize, stride: usize, size: usize| {
        let needed = (size.div_ceil(stride).max(1) - 1) * stride + kernel;
        let total = if size == 0 { 0 } else { needed.saturating_sub(size) };
        (total / 2, total - total / 2)
    };
    let [kh, kw] = conv.kernel_size;
    let [sh, sw] = conv.stride;
    let padding = match conv.padding {
        PaddingConfig2d::Valid => [(0, 0), (0, 0)],
        PaddingConfig2d::Same => [same(kh, sh, h), same(kw, sw, w)],
        PaddingConfig2d::Explicit(top, left, bottom, right) => [(top, bottom), (left, right)],
    };
    ConvOptions::new_with_padding(conv.stride, padding, conv.dilation, conv.groups)
}

/// Mean over the spatial dimensions: `[batch, c, h, w]` → `[batch, c]`.
pub fn global_average_pool(x: Tensor<4>) -> Tensor<2> {
    let [n, c, h, w] = x.dims();
    x.reshape([n, c, h * w]).mean_dim(2).reshape([n, c])
}
