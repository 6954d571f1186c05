//! Loading pretrained weights into the backbones under the parameter names of the framework
//! that trained them — torchvision (`conv1.conv.weight`, `inception3a.branch2.0.bn.running_mean`,
//! …), lukemelas EfficientNet (`_conv_stem.weight`, `_blocks.3._bn1.bias`, …) and peer-bench's
//! SmallCNN (`layers.0.conv.weight`). Each network's name mapping lives in its own file; the
//! file reading and mismatch bookkeeping in [`StateDict`].

mod efficientnet;
mod error;
mod googlenet;
mod small;
mod state_dict;

use std::path::Path;

/// Where a config's weights file is found (in `vidloc-config`, which resolves it on load).
pub use vidloc_config::locate;

use crate::backbone::{Backbone, ConvBn, Network};

pub use efficientnet::load_efficientnet_classifier;
pub use error::{Mismatch, WeightsError};
pub use state_dict::StateDict;

/// Names every loader may leave unused: BatchNorm step counters.
fn is_counter(name: &str) -> bool {
    name.ends_with("num_batches_tracked")
}

/// `conv` ← `{conv_name}.weight`; `bn` ← `{bn_name}.{weight,bias,running_mean,running_var}`.
fn load_conv_bn(
    dict: &mut StateDict,
    block: ConvBn,
    conv_name: &str,
    bn_name: &str,
    first_layer: bool,
) -> ConvBn {
    let mut block = block;
    block.conv.weight = dict.param_adapting(&format!("{conv_name}.weight"), block.conv.weight, first_layer);
    block.bn.gamma = dict.param(&format!("{bn_name}.weight"), block.bn.gamma);
    block.bn.beta = dict.param(&format!("{bn_name}.bias"), block.bn.beta);
    block.bn.running_mean = dict.running(&format!("{bn_name}.running_mean"), block.bn.running_mean);
    block.bn.running_var = dict.running(&format!("{bn_name}.running_var"), block.bn.running_var);
    block
}

impl Backbone {
    /// Loads every parameter from `dict` under the source framework's names.
    fn load_state(self, dict: &mut StateDict) -> Backbone {
        let network = match self.network {
            Network::Small(net) => Network::Small(net.load_state(dict)),
            Network::GoogLeNet(net) => Network::GoogLeNet(net.load_state(dict)),
            Network::EfficientNetLite0(net) => Network::EfficientNetLite0(net.load_state(dict)),
        };
        Backbone {
            network,
            grid: self.grid,
        }
    }
}

/// Replaces `backbone`'s parameters with those in `path` (safetensors or a PyTorch checkpoint)
/// under the names of the framework its architecture comes from (module docs). A first layer
/// with 1 or 4 input channels accepts RGB filters: the depth channel gets their mean.
/// Classifier heads (`fc.*`, `_fc.*`), auxiliary classifiers (`aux1.*`, `aux2.*`) and
/// `num_batches_tracked` are ignored; any other missing, unused or mis-shaped tensor is an error
/// that lists them.
pub fn load_pretrained(backbone: Backbone, path: &Path) -> Result<Backbone, WeightsError> {
    let mut dict = StateDict::open(path)?;
    let loaded = backbone.load_state(&mut dict);
    dict.finish(&loaded.describe(), |name| {
        is_counter(name)
            || ["fc.", "_fc.", "aux1.", "aux2."]
                .iter()
                .any(|prefix| name.starts_with(prefix))
    })?;
    Ok(loaded)
}
