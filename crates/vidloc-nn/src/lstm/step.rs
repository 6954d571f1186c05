//! The BiLSTM's output at **one** step of a window, for streaming
//! ([`crate::inference::Relocalizer`]): per new frame a stream needs the output at one step of
//! the window of its last `T` frames, and [`FusedBiLstm::forward`] would redo all of the window.
//!
//! What can be reused from frame to frame, and what cannot:
//!
//! * The **input projection** `x·W_ih + b` of a frame (both directions, `8H` numbers) does not
//!   depend on the window: [`FusedBiLstm::project_frames`] computes it once per frame and the
//!   stream caches it. (In the full pass it is a `[T, D] × [D, 8H]` matmul per window, the
//!   largest part of the head's arithmetic.)
//! * At step `p` of a window of `n` steps the forward direction has read steps `0..=p` and the
//!   backward one steps `p..n`, each from a zero state; [`LstmStepper::output_at`] runs only
//!   those: `p + 1` forward and `n − p` backward steps (with lag 0, `n` and 1).
//! * The forward **state cannot be carried** from one frame to the next once the window is
//!   full: the next window starts one frame later, from a zero state at its own first frame.
//!   That is what the network was trained on (clips of `T` frames, recurrence from zero at the
//!   clip's start) and what `vidloc eval` runs; a state carried over the whole stream would be
//!   a different function, with inputs (states after hundreds of steps) training never showed.
//!   So the forward direction re-runs over the window: per frame `n` matrix–vector products
//!   `[H] × [H, 4H]`, no matmul over the window's features.
//!
//! Same gate equations as the module's other paths (gate order `i, f, g, o`, `c' = f⊙c + i⊙g`,
//! `h' = o⊙tanh(c')`); the recurrent product is [`vidloc_ops::gemm::matmul_into`] on the calling
//! thread, the gates use the standard library's `exp`, so results agree with
//! [`FusedBiLstm::forward`] to float rounding, not bit for bit (a test compares them); they are
//! deterministic and do not depend on what came before the window.

use burn::prelude::*;

use super::FusedBiLstm;
use vidloc_ops::gemm::{View, matmul_into};

/// Runs a [`FusedBiLstm`]'s recurrences on cached input projections (see the module docs).
#[derive(Clone)]
pub struct LstmStepper {
    hidden: usize,
    /// Recurrent weights per direction, `[H, 4H]` row-major (index 0 forward, 1 backward).
    weights: [Vec<f32>; 2],
}

impl std::fmt::Debug for LstmStepper {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LstmStepper")
            .field("hidden", &self.hidden)
            .finish()
    }
}

impl FusedBiLstm {
    /// The input projection of single frames, both directions, bias included.
    ///
    /// - `x`: `[frames, d_input]`
    /// - returns `[frames, 8H]`, laid out as a time step of the full pass's projection
    ///   (columns `0..4H` forward gates `i, f, g, o`, `4H..8H` backward)
    pub fn project_frames(&self, x: Tensor<2>) -> Tensor<2> {
        x.matmul(self.input_weight.val()) + self.bias.val().unsqueeze::<2>()
    }

    /// A stepper holding a copy of the recurrent weights.
    pub fn stepper(&self) -> LstmStepper {
        let h = self.d_hidden;
        let all = self
            .hidden_weight
            .val()
            .try_into_vec_as::<f32>()
            .expect("float tensor data");
        let (forward, backward) = all.split_at(h * 4 * h);
        LstmStepper {
            hidden: h,
            weights: [forward.to_vec(), backward.to_vec()],
        }
    }
}

impl LstmStepper {
    /// Hidden size `H` of one direction.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// The BiLSTM output at step `position` of the window whose steps' input projections are
    /// `steps` (oldest first, each `8H` numbers, rows of [`FusedBiLstm::project_frames`]).
    ///
    /// Returns `2H` numbers: the forward hidden state after steps `0..=position`, then the
    /// backward one after steps `steps.len()-1` down to `position` (the layout of one time step
    /// of [`FusedBiLstm::forward`]'s output).
    pub fn output_at(&self, steps: &[&[f32]], position: usize) -> Vec<f32> {
        assert!(
            position < steps.len(),
            "position {position} outside a window of {}",
            steps.len()
        );
        let h = self.hidden;
        let mut out = vec![0.0; 2 * h];
        let (forward, backward) = out.split_at_mut(h);
        self.run(0, steps[..=position].iter(), forward);
        self.run(1, steps[position..].iter().rev(), backward);
        out
    }

    /// One direction from a zero state over `steps` in reading order; its last hidden state
    /// goes to `out` (`H`).
    fn run<'a>(&self, direction: usize, steps: impl Iterator<Item = &'a &'a [f32]>, out: &mut [f32]) {
        let h = self.hidden;
        let gates = 4 * h;
        let weights = &self.weights[direction];
        let mut pre = vec![0.0f32; gates];
        let mut cell = vec![0.0f32; h];
        let hidden = out;
        hidden.fill(0.0);
        for (k, x) in steps.enumerate() {
            assert_eq!(x.len(), 2 * gates, "a projected step has 8H numbers");
            pre.copy_from_slice(&x[direction * gates..(direction + 1) * gates]);
            if k > 0 {
                // pre += h · W, in place (the product the kernel's recurrence uses too).
                matmul_into(
                    &mut pre,
                    View::rows(hidden, 1, h),
                    View::rows(weights, h, gates),
                    true,
                    false,
                );
            }
            let (i, rest) = pre.split_at_mut(h);
            let (f, rest) = rest.split_at_mut(h);
            let (g, o) = rest.split_at_mut(h);
            for j in 0..h {
                let c = sigmoid(f[j]) * cell[j] + sigmoid(i[j]) * tanh(g[j]);
                cell[j] = c;
                hidden[j] = sigmoid(o[j]) * tanh(c);
            }
        }
    }
}

#[inline]
fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// `tanh x = 1 − 2 / (e^{2x} + 1)` (absolute error about 1e-7; ±1 at the extremes, never NaN):
/// one `exp`. The standard library's `tanh` (through `expm1`) was a seventh of a streamed
/// frame's time in a profile; this form cut the recurrence's CPU time by about 30 %.
#[inline]
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / ((2.0 * x).exp() + 1.0)
}
