//! torchvision `googlenet` names: `conv1.conv.weight`, `conv1.bn.*`, `inception3a.branch1.*`,
//! `inception3a.branch2.{0,1}.*`, `inception3a.branch3.{0,1}.*`, `inception3a.branch4.1.*`
//! (`branch4.0` is the parameter-free max-pool).

use crate::backbone::ConvBn;
use crate::backbone::googlenet::{GoogLeNet, Inception};

use super::{StateDict, load_conv_bn};

fn basic_conv(dict: &mut StateDict, block: ConvBn, name: &str, first_layer: bool) -> ConvBn {
    load_conv_bn(
        dict,
        block,
        &format!("{name}.conv"),
        &format!("{name}.bn"),
        first_layer,
    )
}

fn pair(dict: &mut StateDict, blocks: Vec<ConvBn>, name: &str) -> Vec<ConvBn> {
    blocks
        .into_iter()
        .enumerate()
        .map(|(i, b)| basic_conv(dict, b, &format!("{name}.{i}"), false))
        .collect()
}

impl Inception {
    fn load_state(self, dict: &mut StateDict, name: &str) -> Inception {
        Inception {
            branch1: basic_conv(dict, self.branch1, &format!("{name}.branch1"), false),
            branch2: pair(dict, self.branch2, &format!("{name}.branch2")),
            branch3: pair(dict, self.branch3, &format!("{name}.branch3")),
            branch4_pool: self.branch4_pool,
            branch4_proj: basic_conv(dict, self.branch4_proj, &format!("{name}.branch4.1"), false),
        }
    }
}

impl GoogLeNet {
    pub(crate) fn load_state(self, dict: &mut StateDict) -> GoogLeNet {
        GoogLeNet {
            conv1: basic_conv(dict, self.conv1, "conv1", true),
            conv2: basic_conv(dict, self.conv2, "conv2", false),
            conv3: basic_conv(dict, self.conv3, "conv3", false),
            inception3a: self.inception3a.load_state(dict, "inception3a"),
            inception3b: self.inception3b.load_state(dict, "inception3b"),
            inception4a: self.inception4a.load_state(dict, "inception4a"),
            inception4b: self.inception4b.load_state(dict, "inception4b"),
            inception4c: self.inception4c.load_state(dict, "inception4c"),
            inception4d: self.inception4d.load_state(dict, "inception4d"),
            inception4e: self.inception4e.load_state(dict, "inception4e"),
            inception5a: self.inception5a.load_state(dict, "inception5a"),
            inception5b: self.inception5b.load_state(dict, "inception5b"),
            ..self
        }
    }
}
