//! The fused BiLSTM reproduces `torch.nn.LSTM(bidirectional=True, batch_first=True)`: same
//! output, same input gradient and same weight gradients for the same weights
//! (golden from tests/golden/make_lstm.py, computed in float64).

mod lstm_support;

use burn::prelude::*;
use lstm_support::{Golden, assert_close, values};
use vidloc_nn::lstm::{FusedBiLstm, PytorchDirection};

const TOL: f32 = 1e-5;

fn direction(golden: &Golden, suffix: &str, device: &Device) -> PytorchDirection {
    PytorchDirection {
        weight_ih: golden.tensor(&format!("weight_ih_l0{suffix}"), device),
        weight_hh: golden.tensor(&format!("weight_hh_l0{suffix}"), device),
        bias_ih: golden.tensor(&format!("bias_ih_l0{suffix}"), device),
        bias_hh: golden.tensor(&format!("bias_hh_l0{suffix}"), device),
    }
}

fn model(golden: &Golden, device: &Device) -> FusedBiLstm {
    FusedBiLstm::from_pytorch(
        direction(golden, "", device),
        direction(golden, "_reverse", device),
    )
}

#[test]
fn forward_matches_pytorch() {
    let golden = Golden::open("lstm_bidir.json");
    let device = Device::flex();
    let lstm = model(&golden, &device);
    let (out, shape) = values(lstm.forward(golden.tensor("input", &device)));
    assert_close(&golden, "output", out, &shape, TOL);
}

#[test]
fn gradients_match_pytorch() {
    let golden = Golden::open("lstm_bidir.json");
    let device = Device::flex().autodiff();
    let lstm = model(&golden, &device);
    let x = golden.tensor::<3>("input", &device).require_grad();
    let loss = (lstm.forward(x.clone()) * golden.tensor::<3>("loss_weights", &device)).sum();
    let loss_value = loss.clone().into_scalar::<f32>() as f64;
    assert!(
        (loss_value - golden.scalar("loss")).abs() < 1e-4,
        "loss {loss_value} vs {}",
        golden.scalar("loss")
    );
    let grads = loss.backward();

    let (gx, shape) = values(x.grad(&grads).expect("input gradient"));
    assert_close(&golden, "input_grad", gx, &shape, TOL);

    let h = lstm.d_hidden;
    let w_ih = lstm.input_weight.grad(&grads).expect("input weight gradient"); // [D, 8H]
    let w_hh = lstm.hidden_weight.grad(&grads).expect("hidden weight gradient"); // [2, H, 4H]
    let bias = lstm.bias.grad(&grads).expect("bias gradient"); // [8H]
    for (dir, suffix) in [(0, ""), (1, "_reverse")] {
        let cols = dir * 4 * h..(dir + 1) * 4 * h;
        let (g, shape) = values(w_ih.clone().slice(s![.., cols.clone()]).transpose());
        assert_close(&golden, &format!("weight_ih_l0{suffix}.grad"), g, &shape, TOL);
        let (g, shape) = values(
            w_hh.clone()
                .slice(s![dir..dir + 1])
                .squeeze_dim::<2>(0)
                .transpose(),
        );
        assert_close(&golden, &format!("weight_hh_l0{suffix}.grad"), g, &shape, TOL);
        // The fused bias is bias_ih + bias_hh, so its gradient equals each one's.
        for which in ["bias_ih", "bias_hh"] {
            let (g, shape) = values(bias.clone().slice(s![cols.clone()]));
            assert_close(&golden, &format!("{which}_l0{suffix}.grad"), g, &shape, TOL);
        }
    }
}

#[test]
fn forget_gate_bias_starts_at_one() {
    let device = Device::flex();
    let lstm = vidloc_nn::lstm::FusedBiLstmConfig {
        d_input: 3,
        d_hidden: 2,
    }
    .init(&device);
    let (bias, _) = values(lstm.bias.val());
    assert_eq!(
        bias,
        vec![0., 0., 1., 1., 0., 0., 0., 0., 0., 0., 1., 1., 0., 0., 0., 0.]
    );
}
