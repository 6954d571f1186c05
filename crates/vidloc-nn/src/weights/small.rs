//! peer-bench `SmallCNN` names: `layers.N.conv.weight`, `layers.N.bn.*`.

use crate::backbone::SmallCnn;

use super::{StateDict, load_conv_bn};

impl SmallCnn {
    pub(crate) fn load_state(self, dict: &mut StateDict) -> SmallCnn {
        let layers = self
            .layers
            .into_iter()
            .enumerate()
            .map(|(i, layer)| {
                let prefix = format!("layers.{i}");
                load_conv_bn(
                    dict,
                    layer,
                    &format!("{prefix}.conv"),
                    &format!("{prefix}.bn"),
                    i == 0,
                )
            })
            .collect();
        SmallCnn { layers }
    }
}
