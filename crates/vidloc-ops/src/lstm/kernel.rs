//! The BiLSTM recurrence as one hand-written CPU kernel over contiguous `f32` buffers, with its
//! hand-written backward pass (back-propagation through time).
//!
//! Why: built from burn tensor operations, one time step costs about a dozen small operations
//! (plus as many autodiff graph nodes), and on a CPU their fixed overhead, not the arithmetic,
//! sets the speed. Here a step is one small matmul (`[B, H] × [H, 4H]`, added in place onto the
//! gate pre-activations by [`crate::skinny`] against weights packed once per sequence) and a single loop over the four gates (compiled for
//! AVX2 too, [`crate::simd`]); the two directions run on two threads. The forward pass keeps what
//! the backward pass needs (activated gates, cell states, their `tanh`, hidden states) in a
//! [`Tape`].
//!
//! Layout. `projected` is the input projection plus bias, `[B, T, 8H]`: columns `0..4H` feed the
//! forward direction, `4H..8H` the backward one, each in PyTorch's gate order `i, f, g, o`.
//! `weights` are the recurrent weights `[2, H, 4H]`. The output is `[B, T, 2H]` (forward hidden
//! state in `0..H`, backward in `H..2H`). Tapes are step-major, `[T, B, ·]`, where step `s` is time
//! `s` for the forward direction and time `T-1-s` for the backward one.

use burn::backend::flex::FlexTensor;

use crate::flex_buffers::{contiguous, f32s, flex};
use crate::gemm::{View, matmul_into};
use crate::simd;
use crate::skinny::{Packed, skinny_into};

/// Sizes of one recurrence.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    pub batch: usize,
    pub time: usize,
    pub hidden: usize,
}

impl Dims {
    /// Reads `B, T, H` from `projected` `[B, T, 8H]` and `weights` `[2, H, 4H]`; `None` when the
    /// shapes do not fit together (the caller then takes the tensor-op path, which reports it).
    /// The sizes of a recurrence over `projected: [B, T, 8H]` with `weights: [2, H, 4H]`, or
    /// `None` for shapes that do not fit together.
    pub fn of_shapes(p: [usize; 3], w: [usize; 3]) -> Option<Dims> {
        let (batch, time, hidden) = (p[0], p[1], w[1]);
        let fits = w[0] == 2 && w[2] == 4 * hidden && p[2] == 8 * hidden && batch * time * hidden > 0;
        fits.then_some(Dims { batch, time, hidden })
    }

    fn gates(&self) -> usize {
        4 * self.hidden
    }

    /// Elements of one step of hidden state, `B·H`.
    fn step_hidden(&self) -> usize {
        self.batch * self.hidden
    }

    /// Elements of one step of gates, `B·4H`.
    fn step_gates(&self) -> usize {
        self.batch * self.gates()
    }

    /// The time index that `direction` reads at `step`.
    fn time_of(&self, direction: usize, step: usize) -> usize {
        if direction == 0 {
            step
        } else {
            self.time - 1 - step
        }
    }
}

/// What one direction's forward pass leaves for its backward pass; all step-major.
#[derive(Clone)]
struct DirectionTape {
    /// Activated gates `[T, B, 4H]`: `σ(i), σ(f), tanh(g), σ(o)`.
    gates: Vec<f32>,
    /// Cell states `c_s`, `[T, B, H]`.
    cells: Vec<f32>,
    /// `tanh(c_s)`, `[T, B, H]`.
    cells_tanh: Vec<f32>,
    /// Hidden states `h_s`, `[T, B, H]`.
    hidden: Vec<f32>,
}

/// The forward pass's saved values, consumed by [`backward`].
#[derive(Clone)]
pub struct Tape {
    dims: Dims,
    /// Recurrent weights `[2, H, 4H]`.
    weights: FlexTensor,
    directions: [DirectionTape; 2],
}

impl std::fmt::Debug for Tape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The buffers are megabytes of floats; the sizes say enough.
        f.debug_struct("Tape")
            .field("dims", &self.dims)
            .finish_non_exhaustive()
    }
}

/// Runs both directions from a zero state.
///
/// - `projected`: `[B, T, 8H]` f32; `weights`: `[2, H, 4H]` f32 (see the module docs)
/// - returns the output `[B, T, 2H]` and the tape for [`backward`]
pub fn forward(projected: &FlexTensor, weights: &FlexTensor, dims: Dims) -> (FlexTensor, Tape) {
    let projected = contiguous(projected);
    let projected = f32s(&projected);
    let weights = weights.to_contiguous();
    let (forward_tape, backward_tape) = rayon::join(
        || forward_direction(0, projected, direction_weights(&weights, 0, dims), dims),
        || forward_direction(1, projected, direction_weights(&weights, 1, dims), dims),
    );
    let directions = [forward_tape, backward_tape];

    let Dims { batch, time, hidden } = dims;
    let mut output = vec![0.0f32; batch * time * 2 * hidden];
    for (direction, tape) in directions.iter().enumerate() {
        for step in 0..time {
            let t = dims.time_of(direction, step);
            for b in 0..batch {
                let src = (step * batch + b) * hidden;
                let dst = (b * time + t) * 2 * hidden + direction * hidden;
                output[dst..dst + hidden].copy_from_slice(&tape.hidden[src..src + hidden]);
            }
        }
    }
    let output = flex(output, [batch, time, 2 * hidden]);
    (
        output,
        Tape {
            dims,
            weights,
            directions,
        },
    )
}

/// Back-propagation through time.
///
/// - `grad_output`: `[B, T, 2H]`, the gradient of the loss with respect to [`forward`]'s output
/// - returns the gradients with respect to `projected` `[B, T, 8H]` and, when `want_weights`, to
///   `weights` `[2, H, 4H]`
pub fn backward(
    tape: &Tape,
    grad_output: &FlexTensor,
    want_weights: bool,
) -> (FlexTensor, Option<FlexTensor>) {
    let dims = tape.dims;
    let grad_output = contiguous(grad_output);
    let grad_output = f32s(&grad_output);
    let run = |direction: usize| {
        // Wᵀ `[4H, H]` packed once per direction for the per-step products.
        let w = direction_weights(&tape.weights, direction, dims);
        let weights_t = Packed::new(View::rows(w, dims.hidden, dims.gates()).t());
        let tape_d = &tape.directions[direction];
        let grad_pre = backward_direction(direction, tape_d, &weights_t, grad_output, dims);
        let grad_weights = want_weights.then(|| recurrent_weight_grad(tape_d, &grad_pre, dims));
        (grad_pre, grad_weights)
    };
    let ((pre_f, w_f), (pre_b, w_b)) = rayon::join(|| run(0), || run(1));

    let Dims { batch, time, hidden } = dims;
    let gates = dims.gates();
    let mut grad_projected = vec![0.0f32; batch * time * 2 * gates];
    for (direction, grad_pre) in [pre_f, pre_b].iter().enumerate() {
        for step in 0..time {
            let t = dims.time_of(direction, step);
            for b in 0..batch {
                let src = (step * batch + b) * gates;
                let dst = (b * time + t) * 2 * gates + direction * gates;
                grad_projected[dst..dst + gates].copy_from_slice(&grad_pre[src..src + gates]);
            }
        }
    }
    let grad_projected = flex(grad_projected, [batch, time, 2 * gates]);
    let grad_weights = match (w_f, w_b) {
        (Some(f), Some(b)) => Some(flex([f, b].concat(), [2, hidden, gates])),
        _ => None,
    };
    (grad_projected, grad_weights)
}

/// One direction's forward recurrence; returns everything its backward pass needs.
fn forward_direction(direction: usize, projected: &[f32], weights: &[f32], dims: Dims) -> DirectionTape {
    let Dims { batch, time, hidden } = dims;
    let gates = dims.gates();
    let (step_h, step_g) = (dims.step_hidden(), dims.step_gates());
    let mut tape = DirectionTape {
        gates: vec![0.0; time * step_g],
        cells: vec![0.0; time * step_h],
        cells_tanh: vec![0.0; time * step_h],
        hidden: vec![0.0; time * step_h],
    };
    let zeros = vec![0.0f32; step_h]; // the initial cell state
    let weights = Packed::new(View::rows(weights, hidden, gates)); // read by every step
    for step in 0..time {
        let t = dims.time_of(direction, step);
        let pre = &mut tape.gates[step * step_g..(step + 1) * step_g];
        for b in 0..batch {
            let src = (b * time + t) * 2 * gates + direction * gates;
            pre[b * gates..(b + 1) * gates].copy_from_slice(&projected[src..src + gates]);
        }
        let (done_hidden, hidden_now) = tape.hidden.split_at_mut(step * step_h);
        let (done_cells, cells_now) = tape.cells.split_at_mut(step * step_h);
        let cells_prev = match step.checked_sub(1) {
            Some(p) => {
                // pre += h_{s-1} × W, in place (each direction is one of two parallel tasks).
                skinny_into(pre, &done_hidden[p * step_h..], &weights, true);
                &done_cells[p * step_h..]
            }
            None => &zeros[..],
        };
        let cells_tanh = &mut tape.cells_tanh[step * step_h..(step + 1) * step_h];
        for b in 0..batch {
            let range = b * hidden..(b + 1) * hidden;
            forward_gates(
                &mut pre[b * gates..(b + 1) * gates],
                &cells_prev[range.clone()],
                &mut cells_now[range.clone()],
                &mut cells_tanh[range.clone()],
                &mut hidden_now[range],
            );
        }
    }
    tape
}

/// One direction's BPTT; returns the gradient with respect to its gate pre-activations
/// `[T, B, 4H]` (step-major), which is also the gradient of its slice of `projected`.
fn backward_direction(
    direction: usize,
    tape: &DirectionTape,
    weights_t: &Packed,
    grad_output: &[f32],
    dims: Dims,
) -> Vec<f32> {
    let Dims { batch, time, hidden } = dims;
    let gates = dims.gates();
    let (step_h, step_g) = (dims.step_hidden(), dims.step_gates());
    let mut grad_pre = vec![0.0f32; time * step_g];
    // Gradients flowing from step s+1 into h_s (through the recurrent matmul) and into c_s.
    let mut grad_h_next = vec![0.0f32; step_h];
    let mut grad_c_next = vec![0.0f32; step_h];
    let zeros = vec![0.0f32; step_h]; // the initial cell state
    for step in (0..time).rev() {
        let t = dims.time_of(direction, step);
        let g_all = &tape.gates[step * step_g..(step + 1) * step_g];
        let ct_all = &tape.cells_tanh[step * step_h..(step + 1) * step_h];
        let c_prev_all = match step.checked_sub(1) {
            Some(p) => &tape.cells[p * step_h..step * step_h],
            None => &zeros[..],
        };
        let dpre_all = &mut grad_pre[step * step_g..(step + 1) * step_g];
        for b in 0..batch {
            let range = b * hidden..(b + 1) * hidden;
            let out = (b * time + t) * 2 * hidden + direction * hidden;
            let inputs = GateInputs {
                gates: &g_all[b * gates..(b + 1) * gates],
                ct: &ct_all[range.clone()],
                c_prev: &c_prev_all[range.clone()],
                dout: &grad_output[out..out + hidden],
                dh_next: &grad_h_next[range.clone()],
            };
            backward_gates(
                inputs,
                &mut dpre_all[b * gates..(b + 1) * gates],
                &mut grad_c_next[range],
            );
        }
        if step > 0 {
            skinny_into(&mut grad_h_next, dpre_all, weights_t, false);
        }
    }
    grad_pre
}

/// `dL/dW = Σ_s h_{s-1}ᵀ · dpre_s` over steps `1..T` as one matmul, `[H, 4H]`.
fn recurrent_weight_grad(tape: &DirectionTape, grad_pre: &[f32], dims: Dims) -> Vec<f32> {
    let Dims { time, hidden, .. } = dims;
    let gates = dims.gates();
    if time < 2 {
        return vec![0.0; hidden * gates];
    }
    let rows = (time - 1) * dims.batch;
    let h_prev = View::rows(&tape.hidden[..rows * hidden], rows, hidden).t();
    let dpre = View::rows(&grad_pre[dims.step_gates()..], rows, gates);
    let mut grad = vec![0.0f32; hidden * gates];
    matmul_into(&mut grad, h_prev, dpre, false, false);
    grad
}

/// One direction's recurrent weights `[H, 4H]` inside `weights` `[2, H, 4H]` (contiguous).
fn direction_weights(weights: &FlexTensor, direction: usize, dims: Dims) -> &[f32] {
    let size = dims.hidden * dims.gates();
    &f32s(weights)[direction * size..(direction + 1) * size]
}

simd::multiversion! {
    /// One batch row's gates and states (`H = c.len()` units): `pre` `[4H]` holds the
    /// pre-activations `i, f, g, o` and is overwritten by the activated gates; writes
    /// `c = σ(i)·tanh(g) + σ(f)·c_prev`, `tanh(c)` and `h = σ(o)·tanh(c)`.
    fn forward_gates(pre: &mut [f32], c_prev: &[f32], c: &mut [f32], c_tanh: &mut [f32], h: &mut [f32]) {
        let n = c.len();
        let (ifg, o) = pre.split_at_mut(3 * n);
        let (i_f, g) = ifg.split_at_mut(2 * n);
        sigmoid_in_place(i_f);
        tanh_in_place(g);
        sigmoid_in_place(o);
        let (i, f) = i_f.split_at(n);
        let (c_prev, c_tanh, h) = (&c_prev[..n], &mut c_tanh[..n], &mut h[..n]);
        for j in 0..n {
            c[j] = i[j] * g[j] + f[j] * c_prev[j];
            c_tanh[j] = tanh(c[j]);
            h[j] = o[j] * c_tanh[j];
        }
    }
}

/// What one batch row's backward gate step reads (`H` units).
struct GateInputs<'a> {
    /// The activated gates `σ(i), σ(f), tanh(g), σ(o)`, `[4H]`.
    gates: &'a [f32],
    /// `tanh(c_s)`.
    ct: &'a [f32],
    /// `c_{s-1}`.
    c_prev: &'a [f32],
    /// The loss's gradient with respect to this step's output `h_s`.
    dout: &'a [f32],
    /// The gradient flowing into `h_s` from step `s+1`.
    dh_next: &'a [f32],
}

simd::multiversion! {
    /// One batch row's gate-gradient step (`H = dc_next.len()` units): writes the gradient
    /// with respect to the pre-activations `i, f, g, o` into `dpre` `[4H]`, and turns
    /// `dc_next` (the gradient flowing into `c_s` from step `s+1`) into the one flowing into
    /// `c_{s-1}`.
    fn backward_gates(inputs: GateInputs<'_>, dpre: &mut [f32], dc_next: &mut [f32]) {
        let n = dc_next.len();
        let GateInputs { gates, ct, c_prev, dout, dh_next } = inputs;
        let (i, f, cand, o) = (&gates[..n], &gates[n..2 * n], &gates[2 * n..3 * n], &gates[3 * n..4 * n]);
        let (di_df, dg_do) = dpre[..4 * n].split_at_mut(2 * n);
        let ((di, df), (dg, d_o)) = (di_df.split_at_mut(n), dg_do.split_at_mut(n));
        let (ct, c_prev, dout, dh_next) = (&ct[..n], &c_prev[..n], &dout[..n], &dh_next[..n]);
        for j in 0..n {
            let dh = dout[j] + dh_next[j];
            let dc = dc_next[j] + dh * o[j] * (1.0 - ct[j] * ct[j]);
            di[j] = dc * cand[j] * i[j] * (1.0 - i[j]);
            df[j] = dc * c_prev[j] * f[j] * (1.0 - f[j]);
            dg[j] = dc * i[j] * (1.0 - cand[j] * cand[j]);
            d_o[j] = dh * ct[j] * o[j] * (1.0 - o[j]);
            dc_next[j] = dc * f[j];
        }
    }
}

#[inline(always)]
fn sigmoid_in_place(values: &mut [f32]) {
    for v in values {
        *v = 1.0 / (1.0 + exp(-*v));
    }
}

#[inline(always)]
fn tanh_in_place(values: &mut [f32]) {
    for v in values {
        *v = tanh(*v);
    }
}

/// `tanh x = 1 - 2 / (e^{2x} + 1)`; absolute error about 1e-7.
#[inline(always)]
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / (exp(2.0 * x) + 1.0)
}

/// `e^x` to about 1e-7 relative error, as straight-line arithmetic so that the gate loops
/// vectorise (libm's `expf`/`tanhf` are calls, and were half the forward pass's time).
///
/// `e^x = 2^n · e^r` with `n = round(x·log₂e)` and `|r| ≤ ln2 / 2`; `e^r` is its degree-6 Taylor
/// polynomial (truncation error below 1.2e-7 on that range), `2^n` is built from its exponent bits.
/// Inputs are clamped to `[-87, 88]`, where `2^n` stays a normal float.
#[inline(always)]
fn exp(x: f32) -> f32 {
    const LOG2_E: f32 = std::f32::consts::LOG2_E;
    // ln 2 split in two so that n·LN2_HI is exact (Cody and Waite).
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    // Adding and subtracting 1.5·2²³ rounds to the nearest integer.
    const ROUND: f32 = 12_582_912.0;
    let x = x.clamp(-87.0, 88.0);
    let n = (x * LOG2_E + ROUND) - ROUND;
    let r = x - n * LN2_HI - n * LN2_LO;
    let p = 1.0 + r * (1.0 + r * (0.5 + r * (1.0 / 6.0 + r * (1.0 / 24.0 + r * (1.0 / 120.0 + r / 720.0)))));
    p * f32::from_bits(((n as i32 + 127) as u32) << 23)
}
