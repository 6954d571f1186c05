//! A fused bidirectional LSTM: the sequence model of VidLoc.
//!
//! burn's stock `BiLstm` runs eight small `Linear` layers per time step and direction, and on a
//! CPU the per-operation overhead of those tiny matmuls dominates. This module does the same
//! arithmetic with far fewer operations. The input projection of **all time steps and both
//! directions** is one `[B·T, D] × [D, 8H]` matmul plus bias, done before the recurrence. The
//! recurrence then runs one of two ways, chosen at run time by [`FusedBiLstm::forward`]:
//!
//! * on the Flex (CPU) backend, with or without autodiff, as **one operation** with a
//!   hand-written forward and backward kernel ([`kernel`], wired into burn by [`flex_op`]): even a
//!   few ops per step leave a CPU waiting on per-op and autodiff-node overhead;
//! * anywhere else (e.g. wgpu), from ordinary tensor operations
//!   ([`FusedBiLstm::forward_tensor_ops`]), so autodiff gives back-propagation through time:
//!   - the two directions advance together: their hidden states are stacked into `[2, B, H]` and
//!     multiplied by the stacked recurrent weights `[2, H, 4H]` in one batched matmul per step
//!     (all four gates at once);
//!   - the backward direction's projected inputs are time-reversed once up front, so step `k`
//!     reads one contiguous slice holding forward time `k` and backward time `T-1-k`; outputs
//!     are stacked once and the backward half flipped back once;
//!   - the per-step slices are cut by recursive halving ([`split_steps`]), which keeps the
//!     backward pass `O(T log T)` rather than `O(T²)` in slice-gradient traffic.
//!
//! Both paths compute the same function (a test checks outputs and all gradients agree). Gate
//! order is PyTorch's `i, f, g, o`; `c' = f⊙c + i⊙g`, `h' = o⊙tanh(c')`, zero initial state. The
//! bias is the sum of PyTorch's `bias_ih` and `bias_hh` ([`FusedBiLstm::from_pytorch`] maps a
//! PyTorch state dict).
//!
//! Streaming ([`step`]): a stream needs the output at one step of a window per new frame;
//! [`FusedBiLstm::project_frames`] projects each frame once and [`LstmStepper`] runs only the
//! recurrence steps that one output depends on.

pub mod step;

pub use step::LstmStepper;

use burn::module::{Module, Param};
use burn::prelude::*;
use burn::tensor::Distribution;
use burn::tensor::activation::{sigmoid, tanh};

/// Hyper-parameters of a [`FusedBiLstm`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FusedBiLstmConfig {
    /// Features per time step of the input.
    pub d_input: usize,
    /// Hidden size `H` of each direction (the output has `2H` features).
    pub d_hidden: usize,
}

/// Fused bidirectional single-layer LSTM, batch-first. See the module docs for the layout.
#[derive(Module, Debug)]
pub struct FusedBiLstm {
    /// Input weights `[d_input, 8H]`: columns `0..4H` are the forward direction's gates
    /// `i, f, g, o` (`H` columns each), `4H..8H` the backward direction's.
    pub input_weight: Param<Tensor<2>>,
    /// Gate biases `[8H]`, same column layout (PyTorch's `bias_ih + bias_hh`).
    pub bias: Param<Tensor<1>>,
    /// Recurrent weights `[2, H, 4H]`: index 0 forward, 1 backward; columns `i, f, g, o`.
    pub hidden_weight: Param<Tensor<3>>,
    /// Hidden size `H` of one direction.
    pub d_hidden: usize,
}

impl FusedBiLstmConfig {
    /// A new LSTM with PyTorch's initialisation (uniform in `±1/√H`) except that the
    /// forget-gate biases start at 1, so early in training the cell remembers by default.
    pub fn init(&self, device: &Device) -> FusedBiLstm {
        let h = self.d_hidden;
        let bound = 1.0 / (h as f64).sqrt();
        let uniform = Distribution::Uniform(-bound, bound);
        let input_weight = Tensor::<2>::random([self.d_input, 8 * h], uniform, device);
        let hidden_weight = Tensor::<3>::random([2, h, 4 * h], uniform, device);
        let bias: Vec<f32> = (0..8 * h)
            .map(|j| if (j % (4 * h)) / h == 1 { 1.0 } else { 0.0 })
            .collect();
        FusedBiLstm {
            input_weight: Param::from_tensor(input_weight),
            bias: Param::from_tensor(Tensor::from_data(TensorData::new(bias, [8 * h]), device)),
            hidden_weight: Param::from_tensor(hidden_weight),
            d_hidden: h,
        }
    }
}

/// The weights of one direction in PyTorch's layout (`torch.nn.LSTM`, gate order `i, f, g, o`).
#[derive(Debug, Clone)]
pub struct PytorchDirection {
    /// `weight_ih_l0`: `[4H, D]`.
    pub weight_ih: Tensor<2>,
    /// `weight_hh_l0`: `[4H, H]`.
    pub weight_hh: Tensor<2>,
    /// `bias_ih_l0`: `[4H]`.
    pub bias_ih: Tensor<1>,
    /// `bias_hh_l0`: `[4H]`.
    pub bias_hh: Tensor<1>,
}

impl FusedBiLstm {
    /// Builds the fused LSTM from PyTorch's per-direction weights (`*_l0` and `*_l0_reverse`).
    pub fn from_pytorch(forward: PytorchDirection, backward: PytorchDirection) -> FusedBiLstm {
        let [four_h, _] = forward.weight_hh.dims();
        let input_weight = Tensor::cat(
            vec![forward.weight_ih.transpose(), backward.weight_ih.transpose()],
            1,
        );
        let hidden_weight = Tensor::stack::<3>(
            vec![forward.weight_hh.transpose(), backward.weight_hh.transpose()],
            0,
        );
        let bias = Tensor::cat(
            vec![
                forward.bias_ih + forward.bias_hh,
                backward.bias_ih + backward.bias_hh,
            ],
            0,
        );
        FusedBiLstm {
            input_weight: Param::from_tensor(input_weight),
            bias: Param::from_tensor(bias),
            hidden_weight: Param::from_tensor(hidden_weight),
            d_hidden: four_h / 4,
        }
    }

    /// Input features per time step.
    pub fn d_input(&self) -> usize {
        self.input_weight.val().dims()[0]
    }

    /// Output features per time step (`2H`).
    pub fn d_output(&self) -> usize {
        2 * self.d_hidden
    }

    /// Runs both directions over the sequence from a zero state, with the fast recurrence
    /// kernel on Flex and [`forward_tensor_ops`](Self::forward_tensor_ops)' recurrence elsewhere.
    ///
    /// - `x`: `[batch, time, d_input]`
    /// - returns `[batch, time, 2H]`: features `0..H` are the forward direction's hidden state
    ///   after reading frames `0..=t`, features `H..2H` the backward direction's after reading
    ///   frames `t..T` (PyTorch's `bidirectional=True` output layout).
    pub fn forward(&self, x: Tensor<3>) -> Tensor<3> {
        let projected = self.project(x);
        let weights = self.hidden_weight.val();
        match vidloc_ops::lstm::recurrence(&projected, &weights) {
            Some(output) => output,
            None => self.recurrence_tensor_ops(projected, weights),
        }
    }

    /// The same function as [`forward`](Self::forward), always built from ordinary tensor
    /// operations (the path for non-Flex devices, and the reference the kernel is tested against).
    ///
    /// - `x`: `[batch, time, d_input]`
    /// - returns `[batch, time, 2H]`, laid out as [`forward`](Self::forward)'s
    pub fn forward_tensor_ops(&self, x: Tensor<3>) -> Tensor<3> {
        let projected = self.project(x);
        self.recurrence_tensor_ops(projected, self.hidden_weight.val())
    }

    /// The input projection of every step and both directions, one matmul.
    ///
    /// - `x`: `[batch, time, d_input]`
    /// - returns `[batch, time, 8H]`: columns `0..4H` the forward direction's gate inputs
    ///   `i, f, g, o` (bias included), `4H..8H` the backward direction's
    fn project(&self, x: Tensor<3>) -> Tensor<3> {
        let [batch, time, d_input] = x.dims();
        let projected = x.reshape([batch * time, d_input]).matmul(self.input_weight.val())
            + self.bias.val().unsqueeze::<2>();
        projected.reshape([batch, time, 8 * self.d_hidden])
    }

    /// The recurrence from tensor operations (see the module docs).
    ///
    /// - `projected`: `[batch, time, 8H]`, from [`project`](Self::project)
    /// - `w_hh`: `[2, H, 4H]`, the recurrent weights
    /// - returns `[batch, time, 2H]`
    fn recurrence_tensor_ops(&self, projected: Tensor<3>, w_hh: Tensor<3>) -> Tensor<3> {
        let [batch, time, _] = projected.dims();
        let h = self.d_hidden;
        let gates = 4 * h;

        // [B, T, 8H] → [T, 2, B, 4H].
        let projected = projected.reshape([batch, time, 2, gates]).permute([1, 2, 0, 3]);
        // Time-reverse the backward direction once so that step k reads row k for both.
        let forward_in = projected.clone().slice(s![.., 0..1]);
        let backward_in = projected.slice(s![.., 1..2]).flip([0]);
        let steps_in = Tensor::cat(vec![forward_in, backward_in], 1); // [T, 2, B, 4H]

        let mut hidden: Option<Tensor<3>> = None; // [2, B, H]
        let mut cell: Option<Tensor<3>> = None; // [2, B, H]
        let mut outputs = Vec::with_capacity(time);
        let mut per_step = Vec::with_capacity(time);
        split_steps(steps_in, &mut per_step);
        for step_in in per_step {
            let step_in: Tensor<3> = step_in.squeeze_dim(0); // [2, B, 4H]
            let pre = match &hidden {
                Some(hidden) => step_in + hidden.clone().matmul(w_hh.clone()),
                None => step_in,
            };
            let [i, f, g, o] = <[Tensor<3>; 4]>::try_from(pre.chunk(4, 2)).expect("4 gate chunks");
            let input_gate = sigmoid(i);
            let candidate = tanh(g);
            let new_cell = match cell.take() {
                Some(cell) => sigmoid(f) * cell + input_gate * candidate,
                None => input_gate * candidate,
            };
            let new_hidden = sigmoid(o) * tanh(new_cell.clone());
            outputs.push(new_hidden.clone());
            hidden = Some(new_hidden);
            cell = Some(new_cell);
        }

        // [T, 2, B, H] → forward half as is, backward half flipped back to real time.
        let all = Tensor::stack::<4>(outputs, 0);
        let forward_out = all.clone().slice(s![.., 0..1]);
        let backward_out = all.slice(s![.., 1..2]).flip([0]);
        Tensor::cat(vec![forward_out, backward_out], 3) // [T, 1, B, 2H]
            .reshape([time, batch, 2 * h])
            .swap_dims(0, 1)
    }
}

/// Splits `[T, ...]` into `T` tensors `[1, ...]` by recursive halving.
///
/// Slicing each step directly out of the whole tensor would make back-propagation quadratic in
/// `T`: the gradient of every slice is a zero tensor of the full size with the slice written in,
/// and the `T` of them are summed. Halving keeps each slice's parent small, so the backward pass
/// costs `O(T log T)` copies of one step instead of `O(T²)`.
fn split_steps(steps: Tensor<4>, out: &mut Vec<Tensor<4>>) {
    let len = steps.dims()[0];
    if len == 1 {
        out.push(steps);
        return;
    }
    let half = len / 2;
    split_steps(steps.clone().narrow(0, 0, half), out);
    split_steps(steps.narrow(0, half, len - half), out);
}
