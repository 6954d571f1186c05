//! Runs the BiLSTM recurrence [`kernel`] as one burn operation on the Flex (CPU) backend, with or
//! without autodiff.
//!
//! Why here and not as a backend extension trait: the kernel only exists for Flex, so the op goes
//! through [`crate::flex_op`] (downcasts with burn's `extension` feature). With autodiff the op
//! is one graph node whose backward step is [`kernel::backward`]; its gradients flow on to the
//! input projection (so to the input, input weights and bias) and to the recurrent weights
//! through burn's ordinary autodiff. Any other device or dtype returns `None`, and the caller
//! falls back to the tensor-op recurrence.

use burn::backend::flex::FlexTensor;
use burn::tensor::Tensor;

pub mod kernel;

use crate::flex_op::{self, FlexOp};
use kernel::{Dims, Tape};

/// The recurrence on Flex, or `None` where the kernel does not apply.
///
/// - `projected`: `[B, T, 8H]`, input projection plus bias (see [`kernel`] for the layout)
/// - `weights`: `[2, H, 4H]`, recurrent weights
/// - returns `[B, T, 2H]`
pub fn recurrence(projected: &Tensor<3>, weights: &Tensor<3>) -> Option<Tensor<3>> {
    let dims = Dims::of_shapes(projected.dims(), weights.dims())?;
    flex_op::apply(&Recurrence(dims), &(projected, weights)).map(|(y, ())| y)
}

/// The fused BiLSTM recurrence: parents are `[projected, weights]`.
struct Recurrence(Dims);

impl FlexOp<2> for Recurrence {
    type Tape = Tape;
    type Extra = ();

    fn forward(
        &self,
        [projected, weights]: [&FlexTensor; 2],
        keep_tape: bool,
    ) -> (FlexTensor, Option<Tape>, ()) {
        let (output, tape) = kernel::forward(projected, weights, self.0);
        (output, keep_tape.then_some(tape), ())
    }

    fn backward(
        tape: &Tape,
        grad_output: &FlexTensor,
        [projected, weights]: [bool; 2],
    ) -> [Option<FlexTensor>; 2] {
        let (grad_projected, grad_weights) = kernel::backward(tape, grad_output, weights);
        [projected.then_some(grad_projected), grad_weights]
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
