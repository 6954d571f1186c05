//! On the Flex backend `FusedBiLstm::forward` runs the recurrence as one hand-written kernel; it
//! must compute the same function as the tensor-op recurrence (`forward_tensor_ops`, the path
//! every other device takes and the one checked against PyTorch in lstm_parity.rs): same output,
//! and with autodiff the same gradients of the input, input weights, bias and recurrent weights.

use burn::prelude::*;
use burn::tensor::Distribution;
use vidloc_nn::lstm::{FusedBiLstm, FusedBiLstmConfig};

/// `(batch, time, d_input, hidden)`: T = 1 (no recurrent step), batch 1, hidden 1, and longer runs;
/// batch 11 leaves a group of three rows in the per-step product (`vidloc_ops::skinny`), hidden
/// 5 a ragged column panel.
const CASES: [(usize, usize, usize, usize); 7] = [
    (1, 1, 3, 2),
    (2, 1, 4, 5),
    (1, 6, 2, 1),
    (3, 5, 4, 3),
    (2, 9, 6, 8),
    (4, 17, 5, 16),
    (11, 4, 3, 5),
];

const TOL: f32 = 1e-5;

fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().expect("f32 tensor")
}

/// Asserts element-wise closeness, relative to the tensor's largest magnitude (at least 1).
fn assert_same(what: &str, fast: Vec<f32>, reference: Vec<f32>) {
    assert_eq!(fast.len(), reference.len(), "{what}: lengths differ");
    let scale = reference.iter().fold(1.0f32, |m, v| m.max(v.abs()));
    for (k, (a, b)) in fast.iter().zip(&reference).enumerate() {
        assert!(
            (a - b).abs() <= TOL * scale,
            "{what}[{k}]: fast {a} vs tensor ops {b}"
        );
    }
}

/// An LSTM with non-trivial weights and bias (the config's init zeroes most of the bias).
fn lstm(d_input: usize, hidden: usize, device: &Device) -> FusedBiLstm {
    let mut lstm = FusedBiLstmConfig {
        d_input,
        d_hidden: hidden,
    }
    .init(device);
    let bias = Tensor::<1>::random([8 * hidden], Distribution::Uniform(-1.0, 1.0), device);
    lstm.bias = burn::module::Param::from_tensor(bias);
    lstm
}

#[test]
fn fast_forward_equals_tensor_ops_without_autodiff() {
    let device = Device::flex();
    for (seed, &(batch, time, d_input, hidden)) in CASES.iter().enumerate() {
        device.seed(seed as u64);
        let lstm = lstm(d_input, hidden, &device);
        let x = Tensor::<3>::random([batch, time, d_input], Distribution::Normal(0.0, 1.5), &device);
        let fast = lstm.forward(x.clone());
        assert_eq!(fast.dims(), [batch, time, 2 * hidden]);
        let what = format!("output B{batch} T{time} H{hidden}");
        assert_same(&what, values(fast), values(lstm.forward_tensor_ops(x)));
    }
}

#[test]
fn fast_gradients_equal_tensor_ops() {
    let device = Device::flex().autodiff();
    for (seed, &(batch, time, d_input, hidden)) in CASES.iter().enumerate() {
        device.seed(100 + seed as u64);
        let lstm = lstm(d_input, hidden, &device);
        let x = Tensor::<3>::random([batch, time, d_input], Distribution::Normal(0.0, 1.5), &device);
        // A weighted sum, so every output element gets its own gradient.
        let weights = Tensor::<3>::random([batch, time, 2 * hidden], Distribution::Normal(0.0, 1.0), &device);
        let run = |forward: &dyn Fn(Tensor<3>) -> Tensor<3>| {
            let x = x.clone().detach().require_grad();
            let out = forward(x.clone());
            let grads = (out.clone() * weights.clone()).sum().backward();
            let grad = |t: Option<Tensor<2>>| values(t.expect("gradient"));
            [
                values(out),
                values(x.grad(&grads).expect("input gradient")),
                grad(lstm.input_weight.grad(&grads)),
                values(lstm.bias.grad(&grads).expect("bias gradient")),
                // With T = 1 the tensor-op path never reads the recurrent weights, so burn has no
                // gradient for them; the kernel reports zeros.
                lstm.hidden_weight
                    .grad(&grads)
                    .map_or(vec![0.0; 8 * hidden * hidden], values),
            ]
        };
        let fast = run(&|x| lstm.forward(x));
        let reference = run(&|x| lstm.forward_tensor_ops(x));
        let names = [
            "output",
            "input grad",
            "input weight grad",
            "bias grad",
            "hidden weight grad",
        ];
        for ((name, f), r) in names.iter().zip(fast).zip(reference) {
            assert_same(&format!("{name} B{batch} T{time} H{hidden}"), f, r);
        }
    }
}

#[test]
fn stepper_output_at_each_step_equals_the_full_pass() {
    // Streaming's path (lstm::step): per-frame input projections, then only the recurrence
    // steps one output depends on. Hidden sizes 1, 3, 5 leave vector tails and odd rows.
    let device = Device::flex();
    for (seed, &(_, time, d_input, hidden)) in CASES.iter().enumerate() {
        device.seed(200 + seed as u64);
        let lstm = lstm(d_input, hidden, &device);
        let x = Tensor::<3>::random([1, time, d_input], Distribution::Normal(0.0, 1.5), &device);
        let full = values(lstm.forward_tensor_ops(x.clone()));
        let projected = values(lstm.project_frames(x.reshape([time, d_input])));
        let steps: Vec<&[f32]> = projected.chunks(8 * hidden).collect();
        let stepper = lstm.stepper();
        for position in 0..time {
            let row = &full[position * 2 * hidden..(position + 1) * 2 * hidden];
            let what = format!("step {position} of T{time} H{hidden}");
            assert_same(&what, stepper.output_at(&steps, position), row.to_vec());
        }
    }
}
