//! The small CNN used by CPU tests, the demo and the benchmark: peer-bench `SmallCNN`,
//! 5 × (3×3 conv stride 2 pad 1, no bias + BatchNorm eps 1e-3 + ReLU) with channels
//! 32-64-128-128-256, then a global average pool to 256 features. Parameter names follow
//! PyTorch's `layers.N.conv.weight` / `layers.N.bn.*`.

use burn::module::Module;
use burn::tensor::{Device, Tensor};

use super::conv_bn::{ConvBn, ConvBnSpec, global_average_pool};

/// Output channels of the five stages.
pub const SMALL_CNN_CHANNELS: [usize; 5] = [32, 64, 128, 128, 256];

#[derive(Module, Debug)]
pub struct SmallCnn {
    pub(crate) layers: Vec<ConvBn>,
}

impl SmallCnn {
    pub fn new(in_channels: usize, device: &Device) -> Self {
        let mut layers = Vec::with_capacity(SMALL_CNN_CHANNELS.len());
        let mut c_in = in_channels;
        for &c_out in &SMALL_CNN_CHANNELS {
            layers.push(ConvBnSpec::basic(c_in, c_out, 3, 2, 1).init(device));
            c_in = c_out;
        }
        SmallCnn { layers }
    }

    /// `x: [batch, in_channels, h, w]` → `[batch, 256]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        global_average_pool(self.feature_map(x))
    }

    /// The last stage's output before pooling: `[batch, in_channels, h, w]` →
    /// `[batch, 256, ⌈h/32⌉, ⌈w/32⌉]`.
    pub fn feature_map(&self, x: Tensor<4>) -> Tensor<4> {
        self.layers.iter().fold(x, |x, layer| layer.forward(x))
    }

    pub fn out_dim(&self) -> usize {
        SMALL_CNN_CHANNELS[SMALL_CNN_CHANNELS.len() - 1]
    }
}
