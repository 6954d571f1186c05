//! Runs the BiLSTM recurrence [`kernel`] as one burn operation on the Flex (CPU) backend, with or
//! without autodiff.
//!
//! Why here and not as a backend extension trait: the kernel only exists for Flex, so instead of
//! routing through `#[backend_extension]` we downcast the two input tensors with
//! [`Tensor::try_into_primitive`] (burn's `extension` feature). With autodiff the op is one graph
//! node whose backward step is [`kernel::backward`]; its gradients flow on to the input
//! projection (so to the input, input weights and bias) and to the recurrent weights through
//! burn's ordinary autodiff. Any other device, dtype or a mix of autodiff and plain tensors
//! returns `None`, and the caller falls back to the tensor-op recurrence.

use std::sync::Arc;

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::{
    BalancedCheckpointing, CheckpointStrategy, NoCheckpointing,
};
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::{Autodiff, DispatchKindConversion, DispatchTensor, Flex};
use burn::tensor::{DType, Tensor};

use super::kernel::{self, Dims, Tape};

/// The recurrence on Flex, or `None` where the kernel does not apply.
///
/// - `projected`: `[B, T, 8H]`, input projection plus bias (see [`kernel`] for the layout)
/// - `weights`: `[2, H, 4H]`, recurrent weights
/// - returns `[B, T, 2H]`
pub(crate) fn recurrence(projected: &Tensor<3>, weights: &Tensor<3>) -> Option<Tensor<3>> {
    if projected.dtype() != DType::F32 || weights.dtype() != DType::F32 {
        return None;
    }
    plain(projected, weights)
        .or_else(|| with_autodiff::<NoCheckpointing>(projected, weights))
        .or_else(|| with_autodiff::<BalancedCheckpointing>(projected, weights))
}

/// Both tensors on plain Flex: the kernel's forward, tape dropped.
fn plain(projected: &Tensor<3>, weights: &Tensor<3>) -> Option<Tensor<3>> {
    let projected = projected.clone().try_into_primitive::<Flex>().ok()?;
    let weights = weights.clone().try_into_primitive::<Flex>().ok()?;
    let dims = Dims::of(&projected, &weights)?;
    let (output, _tape) = kernel::forward(&projected, &weights, dims);
    Some(Tensor::from_primitive::<Flex>(output))
}

/// Both tensors on Flex with autodiff (checkpointing strategy `C`): one tracked op.
fn with_autodiff<C>(projected: &Tensor<3>, weights: &Tensor<3>) -> Option<Tensor<3>>
where
    C: CheckpointStrategy,
    DispatchTensor: DispatchKindConversion<Autodiff<Flex, C>>,
{
    let projected = projected.clone().try_into_primitive::<Autodiff<Flex, C>>().ok()?;
    let weights = weights.clone().try_into_primitive::<Autodiff<Flex, C>>().ok()?;
    let dims = Dims::of(projected.primitive(), weights.primitive())?;
    let output = match RecurrenceBackward
        .prepare::<C>([projected.node(), weights.node()])
        .compute_bound()
        .stateful()
    {
        OpsKind::Tracked(prep) => {
            let (output, tape) = kernel::forward(projected.primitive(), weights.primitive(), dims);
            prep.finish(Arc::new(tape), output)
        }
        OpsKind::UnTracked(prep) => {
            let (output, _tape) = kernel::forward(projected.primitive(), weights.primitive(), dims);
            prep.finish(output)
        }
    };
    Some(Tensor::from_primitive::<Autodiff<Flex, C>>(output))
}

/// The backward step of the fused recurrence: parents are `[projected, weights]`.
#[derive(Debug)]
struct RecurrenceBackward;

impl Backward<Flex, 2> for RecurrenceBackward {
    type State = Arc<Tape>;

    fn backward(self, ops: Ops<Self::State, 2>, grads: &mut Gradients, _checkpointer: &mut Checkpointer) {
        let [projected_node, weights_node] = ops.parents;
        let grad_output = grads.consume::<Flex>(&ops.node);
        let (grad_projected, grad_weights) =
            kernel::backward(&ops.state, &grad_output, weights_node.is_some());
        if let Some(node) = projected_node {
            grads.register::<Flex>(node.id, grad_projected);
        }
        if let (Some(node), Some(grad)) = (weights_node, grad_weights) {
            grads.register::<Flex>(node.id, grad);
        }
    }
}

#[cfg(test)]
mod tests {
    use burn::backend::GradientCheckpointingStrategy;
    use burn::tensor::{Device, Distribution};

    use super::*;

    /// `FusedBiLstm::forward` silently falls back to tensor ops when this returns `None`, so the
    /// kernel/tensor-op equality tests would pass without ever running the kernel: check it runs.
    #[test]
    fn the_kernel_runs_on_flex_with_and_without_autodiff() {
        for (device, tracked) in [(Device::flex(), false), (Device::flex().autodiff(), true)] {
            let track = |t: Tensor<3>| if tracked { t.require_grad() } else { t };
            let projected = track(Tensor::<3>::ones([2, 3, 32], &device));
            let weights = track(Tensor::<3>::ones([2, 4, 16], &device));
            let output = recurrence(&projected, &weights).expect("the kernel applies");
            assert_eq!(output.dims(), [2, 3, 8]);
        }
    }

    /// The op must also be a graph node under balanced gradient checkpointing: its gradient
    /// there equals the one without checkpointing.
    #[test]
    fn balanced_checkpointing_gives_the_same_gradient() {
        let device = Device::flex().autodiff();
        let weight_grad = |strategy: Option<GradientCheckpointingStrategy>| {
            let projected = Tensor::<3>::random([2, 3, 32], Distribution::Normal(0.0, 1.0), &device);
            let weights = Tensor::<3>::random([2, 4, 16], Distribution::Normal(0.0, 1.0), &device);
            let (projected, weights) = match strategy {
                Some(s) => (
                    projected.with_gradient_checkpointing_strategy(s),
                    weights.with_gradient_checkpointing_strategy(s),
                ),
                None => (projected, weights),
            };
            let weights = weights.require_grad();
            let output = recurrence(&projected.require_grad(), &weights).expect("the kernel applies");
            let grads = output.sum().backward();
            weights.grad(&grads).expect("weight gradient").into_data()
        };
        device.seed(7);
        let plain = weight_grad(None);
        device.seed(7);
        let balanced = weight_grad(Some(GradientCheckpointingStrategy::Balanced));
        plain.assert_eq(&balanced, true);
    }

    #[test]
    fn mismatched_shapes_fall_back() {
        let device = Device::flex();
        let projected = Tensor::<3>::ones([2, 3, 24], &device);
        let weights = Tensor::<3>::ones([2, 4, 16], &device);
        assert!(recurrence(&projected, &weights).is_none());
    }
}
