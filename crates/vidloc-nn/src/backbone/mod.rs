//! Image feature extractors ("backbones") shared by the PoseNet and VidLoc models: a small CNN
//! for CPU tests and the demo, torchvision's GoogLeNet (the paper's backbone) and
//! EfficientNet-Lite0 (a lighter pretrained alternative). Each takes 3 (RGB), 4 (RGB-D) or
//! 1 (depth) input channels and returns one feature vector per image.
//!
//! Input convention: RGB scaled to [-1, 1] (`pixel / 127.5 - 1`), which is what both pretrained
//! weight sets expect (torchvision GoogLeNet with `transform_input`, TF EfficientNet-Lite's
//! `(x - 127) / 128`); see [`input`]. Pretrained weights are loaded by
//! [`crate::weights`], which depends on this module (never the other way round).

mod conv_bn;
pub mod efficientnet;
pub mod googlenet;
pub mod input;
pub mod small;

use burn::module::Module;
use burn::tensor::module::adaptive_avg_pool2d;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

pub use conv_bn::{Activation, ConvBn, ConvBnSpec, global_average_pool};
pub use efficientnet::{EfficientNetLite0, EfficientNetLite0Classifier};
pub use googlenet::GoogLeNet;
pub use small::SmallCnn;
/// Which network extracts the features (part of the training configuration).
pub use vidloc_config::BackboneKind;

/// A backbone's architecture: its kind and the number of input channels.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BackboneConfig {
    pub kind: BackboneKind,
    /// 3 for RGB, 4 for RGB-D, 1 for depth only.
    pub in_channels: usize,
}

// One value per model, built once and moved rarely: the variant size difference costs nothing,
// and burn's Module derive does not see through a Box.
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub(crate) enum Network {
    Small(SmallCnn),
    GoogLeNet(GoogLeNet),
    EfficientNetLite0(EfficientNetLite0),
}

/// A feature extractor; see [`BackboneKind`]. Its feature vector pools the network's last
/// feature map over a grid of `[columns, rows]` cells (default `[1, 1]`: the global average pool
/// of PoseNet and the paper) and concatenates the cells, channel-major: a grid keeps where in the
/// image each feature fired, which a small network trained from scratch needs to tell positions
/// apart (see [`with_grid`](Self::with_grid)).
#[derive(Module, Debug)]
pub struct Backbone {
    pub(crate) network: Network,
    #[module(skip)]
    pub(crate) grid: [usize; 2],
}

impl Backbone {
    /// A randomly initialised backbone (seed the device for reproducibility).
    pub fn new(cfg: &BackboneConfig, device: &Device) -> Backbone {
        let network = match &cfg.kind {
            BackboneKind::Small => Network::Small(SmallCnn::new(cfg.in_channels, device)),
            BackboneKind::GoogLeNet { width_multiplier } => {
                Network::GoogLeNet(GoogLeNet::new(cfg.in_channels, *width_multiplier, device))
            }
            BackboneKind::EfficientNetLite0 => {
                Network::EfficientNetLite0(EfficientNetLite0::new(cfg.in_channels, device))
            }
        };
        Backbone {
            network,
            grid: [1, 1],
        }
    }

    /// The same network with its feature map average-pooled to `[columns, rows]` cells
    /// (adaptive pooling: any input size works; a cell count above the map's size repeats
    /// values). `[1, 1]` is the global average pool.
    pub fn with_grid(self, grid: [usize; 2]) -> Backbone {
        Backbone {
            grid: [grid[0].max(1), grid[1].max(1)],
            ..self
        }
    }

    /// The pooling grid `[columns, rows]`.
    pub fn grid(&self) -> [usize; 2] {
        self.grid
    }

    /// `x: [batch, in_channels, height, width]` → features `[batch, out_dim]`.
    pub fn forward(&self, x: Tensor<4>) -> Tensor<2> {
        let map = match &self.network {
            Network::Small(net) => net.feature_map(x),
            Network::GoogLeNet(net) => net.feature_map(x),
            Network::EfficientNetLite0(net) => net.feature_map(x),
        };
        if self.grid == [1, 1] {
            return global_average_pool(map);
        }
        let [columns, rows] = self.grid;
        let [n, c, _, _] = map.dims();
        adaptive_avg_pool2d(map, [rows, columns]).reshape([n, c * rows * columns])
    }

    /// Length of the feature vector [`forward`](Self::forward) returns.
    pub fn out_dim(&self) -> usize {
        let channels = match &self.network {
            Network::Small(net) => net.out_dim(),
            Network::GoogLeNet(net) => net.out_dim(),
            Network::EfficientNetLite0(net) => net.out_dim(),
        };
        channels * self.grid[0] * self.grid[1]
    }

    /// Number of input channels the first layer takes.
    pub fn in_channels(&self) -> usize {
        let first = match &self.network {
            Network::Small(net) => &net.layers[0],
            Network::GoogLeNet(net) => &net.conv1,
            Network::EfficientNetLite0(net) => &net.stem,
        };
        first.conv.weight.lazy_shape().dims::<4>()[1]
    }

    /// Human-readable architecture, for messages.
    pub fn describe(&self) -> String {
        let name = match &self.network {
            Network::Small(_) => "small CNN".to_string(),
            Network::GoogLeNet(net) => format!("GoogLeNet ({} features)", net.out_dim()),
            Network::EfficientNetLite0(_) => "EfficientNet-Lite0".to_string(),
        };
        format!("{name} with {} input channels", self.in_channels())
    }
}
