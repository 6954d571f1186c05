//! GoogLeNet (Inception v1) feature extractor with exactly torchvision's `googlenet` conv and
//! pool layers (= peer-bench `GoogLeNetFeatures`): conv without bias + BatchNorm eps 1e-3 + ReLU,
//! ceil-mode max-pools, inception 3a…5b (branch 3 uses a 3×3 conv, as torchvision does), global
//! average pool → 1024 features. Field names equal torchvision's parameter names so that
//! `weights::googlenet` maps them one to one.
//!
//! A width multiplier scales every channel count (rounded, at least 1) so that tests can run a
//! reduced net; pretrained weights need multiplier 1.

use burn::module::Module;
use burn::nn::PaddingConfig2d;
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::tensor::ops::ConvOptions;
use burn::tensor::{Device, Tensor};

use super::conv_bn::{Activation, ConvBn, ConvBnSpec, global_average_pool};
use vidloc_ops::conv2d::{conv_bn_eval, conv2d};
use vidloc_ops::max_pool::max_pool2d;

/// Channel counts of one inception block, in torchvision's argument order:
/// `(1×1, 3×3 reduce, 3×3, "5×5" reduce, "5×5" (a 3×3 conv), pool projection)`.
type InceptionWidths = [usize; 6];

const INCEPTION_3A: InceptionWidths = [64, 96, 128, 16, 32, 32];
const INCEPTION_3B: InceptionWidths = [128, 128, 192, 32, 96, 64];
const INCEPTION_4A: InceptionWidths = [192, 96, 208, 16, 48, 64];
const INCEPTION_4B: InceptionWidths = [160, 112, 224, 24, 64, 64];
const INCEPTION_4C: InceptionWidths = [128, 128, 256, 24, 64, 64];
const INCEPTION_4D: InceptionWidths = [112, 144, 288, 32, 64, 64];
const INCEPTION_4E: InceptionWidths = [256, 160, 320, 32, 128, 128];
const INCEPTION_5A: InceptionWidths = [256, 160, 320, 32, 128, 128];
const INCEPTION_5B: InceptionWidths = [384, 192, 384, 48, 128, 128];

/// `round(channels · multiplier)`, at least 1. The golden script uses the same rule.
pub fn scale_channels(channels: usize, width_multiplier: f64) -> usize {
    ((channels as f64 * width_multiplier).round() as usize).max(1)
}

fn ceil_pool(kernel: usize, stride: usize, pad: usize) -> MaxPool2d {
    MaxPool2dConfig::new([kernel, kernel])
        .with_strides([stride, stride])
        .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
        .with_ceil_mode(true)
        .init()
}

/// One inception block: four parallel branches concatenated along channels.
#[derive(Module, Debug)]
pub struct Inception {
    pub(crate) branch1: ConvBn,
    /// 1×1 reduce, then 3×3.
    pub(crate) branch2: Vec<ConvBn>,
    /// 1×1 reduce, then 3×3 (torchvision's "5×5" branch).
    pub(crate) branch3: Vec<ConvBn>,
    /// 3×3 stride-1 max-pool, then the 1×1 projection (torchvision's `branch4.1`).
    pub(crate) branch4_pool: MaxPool2d,
    pub(crate) branch4_proj: ConvBn,
}

impl Inception {
    fn new(in_channels: usize, widths: InceptionWidths, multiplier: f64, device: &Device) -> Self {
        let [c1, c3r, c3, c5r, c5, pp] = widths.map(|c| scale_channels(c, multiplier));
        Inception {
            branch1: ConvBnSpec::basic(in_channels, c1, 1, 1, 0).init(device),
            branch2: vec![
                ConvBnSpec::basic(in_channels, c3r, 1, 1, 0).init(device),
                ConvBnSpec::basic(c3r, c3, 3, 1, 1).init(device),
            ],
            branch3: vec![
                ConvBnSpec::basic(in_channels, c5r, 1, 1, 0).init(device),
                ConvBnSpec::basic(c5r, c5, 3, 1, 1).init(device),
            ],
            branch4_pool: ceil_pool(3, 1, 1),
            branch4_proj: ConvBnSpec::basic(in_channels, pp, 1, 1, 0).init(device),
        }
    }

    fn out_channels(&self) -> usize {
        self.branch1.out_channels()
            + self.branch2[1].out_channels()
            + self.branch3[1].out_channels()
            + self.branch4_proj.out_channels()
    }

    /// `x: [batch, c_in, h, w]` → `[batch, c1 + c3 + c5 + pp, h, w]`.
    ///
    /// The three 1×1 convolutions that read `x` (branch 1 and the two reductions) run as one
    /// convolution with their filters stacked: one pass over `x` and one larger matrix product
    /// instead of three; each branch then applies its own BatchNorm to its slice of channels (at
    /// inference the three BatchNorms and ReLUs run in that one convolution's output pass).
    fn forward(&self, x: Tensor<4>) -> Tensor<4> {
        let heads = [&self.branch1, &self.branch2[0], &self.branch3[0]];
        let options = ConvOptions::new([1, 1], [0, 0], [1, 1], 1);
        let layers = heads.map(|b| (b.conv.weight.val(), &b.bn));
        let all_relu = heads.iter().all(|b| b.activation == Activation::Relu);
        let folded = all_relu
            .then(|| conv_bn_eval(&x, &layers, &options, Activation::Relu.clamp()))
            .flatten();
        let fused = match &folded {
            Some(y) => y.clone(),
            None => {
                let weight = Tensor::cat(layers.iter().map(|(w, _)| w.clone()).collect(), 0);
                conv2d(x.clone(), weight, options)
            }
        };
        let mut start = 0;
        let [b1, r2, r3] = heads.map(|b| {
            let width = b.out_channels();
            let slice = fused.clone().narrow(1, start, width);
            start += width;
            if folded.is_some() {
                slice
            } else {
                b.normalize(slice)
            }
        });
        let b2 = self.branch2[1].forward(r2);
        let b3 = self.branch3[1].forward(r3);
        let b4 = self.branch4_proj.forward(max_pool2d(&self.branch4_pool, x));
        Tensor::cat(vec![b1, b2, b3, b4], 1)
    }
}

/// torchvision GoogLeNet without the auxiliary classifiers and the FC layer.
#[derive(Module, Debug)]
pub struct GoogLeNet {
    pub(crate) conv1: ConvBn,
    pub(crate) conv2: ConvBn,
    pub(crate) conv3: ConvBn,
    pub(crate) inception3a: Inception,
    pub(crate) inception3b: Inception,
    pub(crate) inception4a: Inception,
    pub(crate) inception4b: Inception,
    pub(crate) inception4c: Inception,
    pub(crate) inception4d: Inception,
    pub(crate) inception4e: Inception,
    pub(crate) inception5a: Inception,
    pub(crate) inception5b: Inception,
    pub(crate) pool_3x3_s2: MaxPool2d,
    pub(crate) pool_2x2_s2: MaxPool2d,
}

impl GoogLeNet {
    pub fn new(in_channels: usize, width_multiplier: f64, device: &Device) -> Self {
        let m = width_multiplier;
        let c64 = scale_channels(64, m);
        let c192 = scale_channels(192, m);
        let conv1 = ConvBnSpec::basic(in_channels, c64, 7, 2, 3).init(device);
        let conv2 = ConvBnSpec::basic(c64, c64, 1, 1, 0).init(device);
        let conv3 = ConvBnSpec::basic(c64, c192, 3, 1, 1).init(device);
        let mut c_in = c192;
        let mut next = |widths: InceptionWidths| {
            let block = Inception::new(c_in, widths, m, device);
            c_in = block.out_channels();
            block
        };
        GoogLeNet {
            conv1,
            conv2,
            conv3,
            inception3a: next(INCEPTION_3A),
            inception3b: next(INCEPTION_3B),
            inception4a: next(INCEPTION_4A),
            inception4b: next(INCEPTION_4B),
            inception4c: next(INCEPTION_4C),
            inception4d: next(INCEPTION_4D),
            inception4e: next(INCEPTION_4E),
            inception5a: next(INCEPTION_5A),
            inception5b: next(INCEPTION_5B),
            pool_3x3_s2: ceil_pool(3, 2, 0),
            pool_2x2_s2: ceil_pool(2, 2, 0),
        }
    }

    /// `x: [batch, in_channels, h, w]` → `[batch, out_dim]` (1024 at full width).
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        global_average_pool(self.feature_map(x))
    }

    /// Inception 5b's output before the average pool: `[batch, in_channels, h, w]` →
    /// `[batch, out_dim, ⌈h/32⌉, ⌈w/32⌉]` (7×7 at 224²).
    pub fn feature_map(&self, x: Tensor<4>) -> Tensor<4> {
        let x = max_pool2d(&self.pool_3x3_s2, self.conv1.forward(x));
        let x = max_pool2d(&self.pool_3x3_s2, self.conv3.forward(self.conv2.forward(x)));
        let x = self.inception3b.forward(self.inception3a.forward(x));
        let x = max_pool2d(&self.pool_3x3_s2, x);
        let x = [
            &self.inception4a,
            &self.inception4b,
            &self.inception4c,
            &self.inception4d,
            &self.inception4e,
        ]
        .iter()
        .fold(x, |x, block| block.forward(x));
        let x = max_pool2d(&self.pool_2x2_s2, x);
        self.inception5b.forward(self.inception5a.forward(x))
    }

    pub fn out_dim(&self) -> usize {
        self.inception5b.out_channels()
    }
}
