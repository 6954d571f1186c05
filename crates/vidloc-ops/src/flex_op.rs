//! The one place a hand-written Flex kernel is wired into burn: an operation states its forward
//! and backward kernels ([`FlexOp`]), and [`apply`] runs it on plain Flex, or as one tracked
//! autodiff node (with or without gradient checkpointing) whose backward step registers the
//! gradient of every input that needs one. Elsewhere (another device, another dtype) it returns
//! `None` and the caller runs burn's own operations, so models stay device-agnostic.
//!
//! Why: the convolution, the max-pool, the BatchNorm and the LSTM recurrence each carried the
//! same ~50 lines of dispatch (downcast with `try_into_primitive`, `prepare().compute_bound()
//! .stateful()`, the tracked/untracked match, `from_primitive`, a `Backward` impl calling
//! `consume`/`register`); the next op would have copied them a fifth time.
//!
//! Inputs are tuples of tensors of any rank ([`Inputs`]). On the tracked path an input that is on
//! plain Flex while another is tracked (a batch fed to a model on the autodiff device without
//! converting it) joins as a constant.

use std::marker::PhantomData;
use std::sync::Arc;

use burn::backend::autodiff::checkpoint::base::Checkpointer;
use burn::backend::autodiff::checkpoint::strategy::{
    BalancedCheckpointing, CheckpointStrategy, NoCheckpointing,
};
use burn::backend::autodiff::grads::Gradients;
use burn::backend::autodiff::ops::{Backward, Ops, OpsKind};
use burn::backend::flex::FlexTensor;
use burn::backend::{Autodiff, AutodiffBackend, DispatchKindConversion, DispatchTensor, Flex};
use burn::tensor::{BackendPrimitive, DType, Float, Tensor};

/// A Flex tensor inside the autodiff backend with checkpointing strategy `C`.
type Tracked<C> = <Float as BackendPrimitive<Autodiff<Flex, C>>>::Primitive;

/// A hand-written operation with `N` tensor inputs and one output.
pub trait FlexOp<const N: usize>: Send + 'static {
    /// What the backward step needs from the forward pass.
    type Tape: Send + Sync + 'static;
    /// What the caller gets besides the output (the BatchNorm's batch statistics; `()` for most).
    type Extra;

    /// The output for `inputs`, and the tape when `keep_tape` (a tracked node that will
    /// run its backward step).
    fn forward(
        &self,
        inputs: [&FlexTensor; N],
        keep_tape: bool,
    ) -> (FlexTensor, Option<Self::Tape>, Self::Extra);

    /// The gradient of each input whose `needed` flag is set, from the output's gradient.
    fn backward(tape: &Self::Tape, grad_output: &FlexTensor, needed: [bool; N]) -> [Option<FlexTensor>; N];
}

/// Tensors an op reads: a tuple of f32 tensors of any ranks, as backend primitives.
pub trait Inputs<const N: usize> {
    /// Whether every input is f32 (the kernels' dtype).
    fn all_f32(&self) -> bool;
    /// All on plain Flex.
    fn plain(&self) -> Option<[FlexTensor; N]>;
    /// All on Flex with autodiff under `C` (plain Flex inputs lifted as constants).
    fn tracked<C: CheckpointStrategy>(&self) -> Option<[Tracked<C>; N]>
    where
        DispatchTensor: DispatchKindConversion<Autodiff<Flex, C>>;
}

fn plain_one<const D: usize>(t: &Tensor<D>) -> Option<FlexTensor> {
    t.clone().try_into_primitive::<Flex>().ok()
}

fn tracked_one<C: CheckpointStrategy, const D: usize>(t: &Tensor<D>) -> Option<Tracked<C>>
where
    DispatchTensor: DispatchKindConversion<Autodiff<Flex, C>>,
{
    match t.clone().try_into_primitive::<Autodiff<Flex, C>>() {
        Ok(x) => Some(x),
        Err(_) => Some(Autodiff::<Flex, C>::from_inner(plain_one(t)?)),
    }
}

macro_rules! inputs_for_tuple {
    ($n:literal; $($t:ident . $i:tt),+) => {
        impl<$(const $t: usize),+> Inputs<$n> for ($(&Tensor<$t>,)+) {
            fn all_f32(&self) -> bool {
                $(self.$i.dtype() == DType::F32)&&+
            }
            fn plain(&self) -> Option<[FlexTensor; $n]> {
                Some([$(plain_one(self.$i)?),+])
            }
            fn tracked<S: CheckpointStrategy>(&self) -> Option<[Tracked<S>; $n]>
            where
                DispatchTensor: DispatchKindConversion<Autodiff<Flex, S>>,
            {
                Some([$(tracked_one::<S, $t>(self.$i)?),+])
            }
        }
    };
}

inputs_for_tuple!(1; A.0);
inputs_for_tuple!(2; A.0, B.1);
inputs_for_tuple!(3; A.0, B.1, E.2);

/// `op` on `inputs`: plain Flex, else tracked Flex (no checkpointing, then balanced), else
/// `None`. The output has rank `D`.
pub fn apply<O, I, const N: usize, const D: usize>(op: &O, inputs: &I) -> Option<(Tensor<D>, O::Extra)>
where
    O: FlexOp<N>,
    I: Inputs<N>,
{
    if !inputs.all_f32() {
        return None;
    }
    if let Some(xs) = inputs.plain() {
        let (output, _, extra) = op.forward(xs.each_ref(), false);
        return Some((Tensor::from_primitive::<Flex>(output), extra));
    }
    apply_tracked(op, inputs)
}

/// [`apply`] without the plain path: for an op whose plain (inference) form is another kernel
/// (the BatchNorm's running statistics).
pub fn apply_tracked<O, I, const N: usize, const D: usize>(
    op: &O,
    inputs: &I,
) -> Option<(Tensor<D>, O::Extra)>
where
    O: FlexOp<N>,
    I: Inputs<N>,
{
    if !inputs.all_f32() {
        return None;
    }
    tracked::<NoCheckpointing, O, I, N, D>(op, inputs)
        .or_else(|| tracked::<BalancedCheckpointing, O, I, N, D>(op, inputs))
}

fn tracked<C, O, I, const N: usize, const D: usize>(op: &O, inputs: &I) -> Option<(Tensor<D>, O::Extra)>
where
    C: CheckpointStrategy,
    O: FlexOp<N>,
    I: Inputs<N>,
    DispatchTensor: DispatchKindConversion<Autodiff<Flex, C>>,
{
    let xs = inputs.tracked::<C>()?;
    let nodes = xs.each_ref().map(|x| x.node());
    let primitives = xs.each_ref().map(|x| x.primitive());
    let step = Step::<O> { op: PhantomData };
    let (output, extra) = match step.prepare::<C>(nodes).compute_bound().stateful() {
        OpsKind::Tracked(prep) => {
            let (output, tape, extra) = op.forward(primitives, true);
            // An op that returns no tape while asked for one cannot be differentiated: untracked.
            let tape = tape?;
            (prep.finish(Arc::new(Held(tape)), output), extra)
        }
        OpsKind::UnTracked(prep) => {
            let (output, _, extra) = op.forward(primitives, false);
            (prep.finish(output), extra)
        }
    };
    Some((Tensor::from_primitive::<Autodiff<Flex, C>>(output), extra))
}

/// An op's tape as the autodiff graph stores it (burn wants `Debug` state; tapes hold buffers).
struct Held<T>(T);

impl<T> std::fmt::Debug for Held<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("FlexOp tape")
    }
}

/// The backward step of op `O`.
struct Step<O> {
    op: PhantomData<fn() -> O>,
}

impl<O> std::fmt::Debug for Step<O> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "FlexOp step ({})", std::any::type_name::<O>())
    }
}

impl<O: FlexOp<N>, const N: usize> Backward<Flex, N> for Step<O> {
    type State = Arc<Held<O::Tape>>;

    fn backward(self, ops: Ops<Self::State, N>, grads: &mut Gradients, _checkpointer: &mut Checkpointer) {
        let grad_output = grads.consume::<Flex>(&ops.node);
        let needed = ops.parents.each_ref().map(Option::is_some);
        let input_grads = O::backward(&ops.state.0, &grad_output, needed);
        for (parent, grad) in ops.parents.into_iter().zip(input_grads) {
            if let (Some(node), Some(grad)) = (parent, grad) {
                grads.register::<Flex>(node.id, grad);
            }
        }
    }
}
