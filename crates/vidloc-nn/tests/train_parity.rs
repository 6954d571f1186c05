//! One VidLoc training step against PyTorch (golden from tests/golden/make_train_step.py): small
//! CNN (train-mode batch norm) on every frame of a clip, fused BiLSTM, linear head, quaternion
//! normalisation and the pose loss must give the same loss and the same gradients for every
//! parameter within 1e-4.

mod lstm_support;

use burn::module::{Module, ModuleVisitor, Param};
use burn::nn::Linear;
use burn::prelude::*;
use lstm_support::{Golden, assert_close, values};
use serde_json::Value;
use vidloc_nn::backbone::{Backbone, BackboneConfig, BackboneKind};
use vidloc_nn::heads::{Stochastic, VidLocHead};
use vidloc_nn::loss::{LossWeights, pose_loss};
use vidloc_nn::lstm::{FusedBiLstm, PytorchDirection};
use vidloc_nn::model::{Network, SequenceHead, SequenceOutput, VidLoc};
use vidloc_nn::weights::load_pretrained;

const TOL: f32 = 1e-4;

fn direction(golden: &Golden, suffix: &str, device: &Device) -> PytorchDirection {
    PytorchDirection {
        weight_ih: golden.tensor(&format!("lstm.weight_ih_l0{suffix}"), device),
        weight_hh: golden.tensor(&format!("lstm.weight_hh_l0{suffix}"), device),
        bias_ih: golden.tensor(&format!("lstm.bias_ih_l0{suffix}"), device),
        bias_hh: golden.tensor(&format!("lstm.bias_hh_l0{suffix}"), device),
    }
}

fn network(golden: &Golden, device: &Device) -> Network {
    let weights = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/backbone/small_cnn_bf16.pth"
    );
    let backbone = Backbone::new(
        &BackboneConfig {
            kind: BackboneKind::Small,
            in_channels: 3,
        },
        device,
    );
    let backbone = load_pretrained(backbone, weights.as_ref()).expect("backbone golden weights");
    let lstm = FusedBiLstm::from_pytorch(
        direction(golden, "", device),
        direction(golden, "_reverse", device),
    );
    let fc = Linear {
        weight: Param::from_tensor(golden.tensor::<2>("fc.weight", device).transpose()),
        bias: Some(Param::from_tensor(golden.tensor("fc.bias", device))),
    };
    let head = SequenceHead::Pose(VidLocHead {
        lstm,
        fc,
        dropout: 0.0,
    });
    Network::VidLoc(VidLoc { backbone, head })
}

/// Every float parameter of the backbone with its module path.
struct Collect<'a> {
    grads: &'a burn::tensor::Gradients,
    path: Vec<String>,
    /// `(path, flattened gradient)`; `None` when the parameter got no gradient.
    params: Vec<(String, Option<Tensor<1>>)>,
}

impl ModuleVisitor for Collect<'_> {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }
    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let grad = param.val().grad(self.grads).map(|g| g.flatten(0, D - 1));
        self.params.push((self.path.join("."), grad));
    }
}

/// `layers.i.conv.weight` / `layers.i.bn.{weight,bias}` (PyTorch) for a burn parameter path.
fn pytorch_name(path: &str) -> Option<String> {
    let tail = &path[path.find("layers.")?..];
    Some(tail.replace(".gamma", ".weight").replace(".beta", ".bias"))
}

#[test]
fn one_training_step_matches_pytorch() {
    let golden = Golden::open("train_step.json");
    let device = Device::flex().autodiff();
    let net = network(&golden, &device);
    let alpha: Vec<f64> = serde_json::from_str::<Value>(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/golden/train_step.json"
        ))
        .unwrap(),
    )
    .unwrap()["alpha"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let weights = LossWeights {
        translation: alpha[0],
        rotation: alpha[1],
    };

    let SequenceOutput::Pose(pred) = net.forward(golden.tensor("input", &device), Stochastic::On) else {
        panic!("pose head gives poses")
    };
    let (p, shape) = values(pred.clone());
    assert_close(&golden, "prediction", p, &shape, TOL);
    let loss = pose_loss(pred, golden.tensor("target", &device), weights);
    let loss_value = loss.clone().into_scalar::<f32>() as f64;
    assert!(
        (loss_value - golden.scalar("loss")).abs() < 1e-4,
        "loss {loss_value} vs {}",
        golden.scalar("loss")
    );
    let grads = loss.backward();

    let Network::VidLoc(VidLoc {
        backbone,
        head: SequenceHead::Pose(head),
    }) = &net
    else {
        unreachable!()
    };
    // Head: the fused LSTM's gradients split back into PyTorch's per-direction tensors.
    let h = head.lstm.d_hidden;
    let w_ih = head.lstm.input_weight.grad(&grads).unwrap();
    let w_hh = head.lstm.hidden_weight.grad(&grads).unwrap();
    let bias = head.lstm.bias.grad(&grads).unwrap();
    for (dir, suffix) in [(0, ""), (1, "_reverse")] {
        let cols = dir * 4 * h..(dir + 1) * 4 * h;
        let (g, s) = values(w_ih.clone().slice(s![.., cols.clone()]).transpose());
        assert_close(&golden, &format!("lstm.weight_ih_l0{suffix}.grad"), g, &s, TOL);
        let (g, s) = values(
            w_hh.clone()
                .slice(s![dir..dir + 1])
                .squeeze_dim::<2>(0)
                .transpose(),
        );
        assert_close(&golden, &format!("lstm.weight_hh_l0{suffix}.grad"), g, &s, TOL);
        let (g, s) = values(bias.clone().slice(s![cols]));
        assert_close(&golden, &format!("lstm.bias_ih_l0{suffix}.grad"), g, &s, TOL);
    }
    let (g, s) = values(head.fc.weight.grad(&grads).unwrap().transpose());
    assert_close(&golden, "fc.weight.grad", g, &s, TOL);
    let (g, s) = values(head.fc.bias.as_ref().unwrap().grad(&grads).unwrap());
    assert_close(&golden, "fc.bias.grad", g, &s, TOL);

    // Backbone: sum, norm and a strided sample of every tensor's gradient.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/train_step.json"
    ))
    .unwrap();
    let root: Value = serde_json::from_str(&text).unwrap();
    let expected = root["backbone_grads"].as_object().unwrap();
    let stride = root["stride"].as_u64().unwrap() as usize;
    let mut collect = Collect {
        grads: &grads,
        path: Vec::new(),
        params: Vec::new(),
    };
    backbone.visit(&mut collect);
    let mut checked = 0;
    for (path, grad) in collect.params {
        if path.ends_with("running_mean") || path.ends_with("running_var") {
            continue; // batch-norm statistics: state, not trained
        }
        let name = pytorch_name(&path).unwrap_or_else(|| panic!("unexpected backbone parameter {path}"));
        let reference = &expected
            .get(&name)
            .unwrap_or_else(|| panic!("golden lacks {name} ({path})"));
        let grad = grad.unwrap_or_else(|| panic!("no gradient for {path}"));
        let (g, _) = values(grad);
        let sum: f64 = g.iter().map(|&v| v as f64).sum();
        let norm: f64 = g.iter().map(|&v| (v as f64).powi(2)).sum::<f64>().sqrt();
        let close = |a: f64, b: f64| (a - b).abs() <= TOL as f64 * (1.0 + b.abs());
        assert!(
            close(sum, reference["sum"].as_f64().unwrap()),
            "{name}: gradient sum {sum} vs {}",
            reference["sum"]
        );
        assert!(
            close(norm, reference["norm"].as_f64().unwrap()),
            "{name}: gradient norm {norm} vs {}",
            reference["norm"]
        );
        for (k, want) in reference["sampled"].as_array().unwrap().iter().enumerate() {
            let (got, want) = (g[k * stride], want.as_f64().unwrap() as f32);
            assert!(
                (got - want).abs() <= TOL,
                "{name}[{}]: {got} vs {want}",
                k * stride
            );
        }
        checked += 1;
    }
    assert_eq!(
        checked,
        expected.len(),
        "every backbone tensor with a gradient is compared"
    );
}
