//! Backbones against PyTorch: the same seeded weights (torchvision / peer-bench names) must give
//! the same features in eval mode (running statistics) and in train mode (batch statistics).
//! Golden files and the script that made them: tests/golden/backbone/.

use std::path::PathBuf;

use burn::tensor::{Device, Tensor, TensorData};
use vidloc_nn::backbone::{Backbone, BackboneConfig, BackboneKind};
use vidloc_nn::weights::WeightsError;
use vidloc_nn::weights::load_pretrained;

const TOLERANCE: f32 = 1e-4;

fn golden(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/backbone")).join(name)
}

/// A float32 tensor from io.safetensors as (shape, values).
fn io(name: &str) -> (Vec<usize>, Vec<f32>) {
    let bytes = std::fs::read(golden("io.safetensors")).expect("read io.safetensors");
    let file = safetensors::SafeTensors::deserialize(&bytes).expect("parse io.safetensors");
    let view = file.tensor(name).expect("tensor in io.safetensors");
    let values = view
        .data()
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    (view.shape().to_vec(), values)
}

fn input(name: &str, device: &Device) -> Tensor<4> {
    let (shape, values) = io(name);
    Tensor::from_data(
        TensorData::new(values, [shape[0], shape[1], shape[2], shape[3]]),
        device,
    )
}

fn max_abs_diff(ours: Tensor<2>, reference: &[f32]) -> f32 {
    let ours: Vec<f32> = ours.into_data().try_to_vec::<f32>().expect("f32 features");
    assert_eq!(ours.len(), reference.len(), "feature count");
    ours.iter()
        .zip(reference)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
}

fn googlenet_config(in_channels: usize) -> BackboneConfig {
    BackboneConfig {
        kind: BackboneKind::GoogLeNet {
            width_multiplier: 0.125,
        },
        in_channels,
    }
}

fn small_config() -> BackboneConfig {
    BackboneConfig {
        kind: BackboneKind::Small,
        in_channels: 3,
    }
}

fn loaded(cfg: &BackboneConfig, weights: &str, device: &Device) -> Backbone {
    load_pretrained(Backbone::new(cfg, device), &golden(weights)).expect("golden weights load")
}

/// Runs `cfg` with `weights` on `device` and compares with the PyTorch output `expected`.
fn check(cfg: &BackboneConfig, weights: &str, input_name: &str, expected: &str, device: &Device) {
    let net = loaded(cfg, weights, device);
    let (shape, reference) = io(expected);
    let features = net.forward(input(input_name, device));
    assert_eq!(features.dims(), [shape[0], shape[1]]);
    assert_eq!(net.out_dim(), shape[1]);
    let err = max_abs_diff(features, &reference);
    eprintln!("{expected}: max |burn - pytorch| = {err:.3e}");
    assert!(err <= TOLERANCE, "{expected}: max abs error {err} > {TOLERANCE}");
}

#[test]
fn googlenet_eval_mode_matches_pytorch() {
    let d = Device::flex();
    check(
        &googlenet_config(3),
        "googlenet_w0125.safetensors",
        "googlenet_input",
        "googlenet_eval",
        &d,
    );
}

#[test]
fn googlenet_train_mode_batchnorm_matches_pytorch() {
    let d = Device::flex().autodiff();
    check(
        &googlenet_config(3),
        "googlenet_w0125.safetensors",
        "googlenet_input",
        "googlenet_train",
        &d,
    );
}

#[test]
fn small_cnn_eval_mode_matches_pytorch() {
    let d = Device::flex();
    check(
        &small_config(),
        "small_cnn_bf16.pth",
        "small_input",
        "small_eval",
        &d,
    );
}

#[test]
fn small_cnn_train_mode_batchnorm_matches_pytorch() {
    let d = Device::flex().autodiff();
    check(
        &small_config(),
        "small_cnn_bf16.pth",
        "small_input",
        "small_train",
        &d,
    );
}

#[test]
fn rgbd_net_with_zero_depth_equals_the_rgb_net() {
    let d = Device::flex();
    let rgbd = loaded(&googlenet_config(4), "googlenet_w0125.safetensors", &d);
    let x = input("googlenet_input", &d);
    let [n, _, h, w] = x.dims();
    let x4 = Tensor::cat(vec![x, Tensor::zeros([n, 1, h, w], &d)], 1);
    let (_, reference) = io("googlenet_eval");
    let err = max_abs_diff(rgbd.forward(x4), &reference);
    assert!(
        err <= TOLERANCE,
        "RGB-D net with zero depth differs from RGB by {err}"
    );
}

#[test]
fn depth_only_filters_are_the_rgb_mean() {
    // conv(mean_c w_c, d) == conv(w, [d/3, d/3, d/3]) for every filter, so the depth-only net on d
    // must equal the RGB net on d/3 replicated over three channels.
    let d = Device::flex();
    let depth = loaded(&googlenet_config(1), "googlenet_w0125.safetensors", &d);
    let rgb = loaded(&googlenet_config(3), "googlenet_w0125.safetensors", &d);
    let x = input("googlenet_input", &d).narrow(1, 0, 1);
    let replicated = Tensor::cat(vec![x.clone(), x.clone(), x.clone()], 1).div_scalar(3.0);
    let want: Vec<f32> = rgb
        .forward(replicated)
        .into_data()
        .try_to_vec::<f32>()
        .expect("f32");
    let err = max_abs_diff(depth.forward(x), &want);
    assert!(
        err <= TOLERANCE,
        "depth-only net differs from RGB on d/3 by {err}"
    );
}

#[test]
fn wrong_architecture_lists_missing_and_unexpected_names() {
    let d = Device::flex();
    let err = load_pretrained(
        Backbone::new(&googlenet_config(3), &d),
        &golden("small_cnn_bf16.pth"),
    )
    .expect_err("small CNN weights must not load into GoogLeNet");
    let msg = err.to_string();
    assert!(matches!(err, WeightsError::Mismatch { .. }), "{msg}");
    assert!(msg.contains("small_cnn_bf16.pth"), "names the file: {msg}");
    assert!(
        msg.contains("missing (conv1.conv.weight, conv1.bn.weight"),
        "lists missing names: {msg}"
    );
    assert!(
        msg.contains("unexpected (layers.0.bn.bias, layers.0.bn.running_mean"),
        "lists unexpected names: {msg}"
    );
    assert!(!msg.contains('\n'), "one line: {msg}");
}

#[test]
fn wrong_width_reports_shape_mismatches() {
    let d = Device::flex();
    let cfg = BackboneConfig {
        kind: BackboneKind::GoogLeNet {
            width_multiplier: 0.25,
        },
        in_channels: 3,
    };
    let err = load_pretrained(Backbone::new(&cfg, &d), &golden("googlenet_w0125.safetensors"))
        .expect_err("width-1/8 weights must not load into a width-1/4 net");
    let msg = err.to_string();
    assert!(
        msg.contains("shape mismatches (conv1.conv.weight: file [8, 3, 7, 7] vs network [16, 3, 7, 7]"),
        "{msg}"
    );
}

#[test]
fn unreadable_files_name_the_path() {
    let d = Device::flex();
    let dir = tempfile::tempdir().expect("tempdir");
    let garbage = dir.path().join("garbage.pth");
    std::fs::write(&garbage, b"this is not a checkpoint at all").expect("write");
    for path in [garbage, dir.path().join("absent.safetensors")] {
        let err = load_pretrained(Backbone::new(&small_config(), &d), &path).expect_err("must fail");
        assert!(matches!(err, WeightsError::Read { .. }), "{err}");
        assert!(err.to_string().starts_with(&path.display().to_string()), "{err}");
    }
}

#[test]
fn grid_features_are_cells_whose_mean_is_the_global_average() {
    let device = Device::flex();
    device.seed(3);
    let gap = Backbone::new(&small_config(), &device);
    assert_eq!(gap.out_dim(), 256);
    let grid = gap.clone().with_grid([2, 3]);
    assert_eq!((grid.grid(), grid.out_dim()), ([2, 3], 256 * 6));
    // 64 wide, 96 high: five stride-2 stages leave a map of 2 columns × 3 rows, one per cell.
    let x = Tensor::<4>::random(
        [2, 3, 96, 64],
        burn::tensor::Distribution::Normal(0.0, 1.0),
        &device,
    );
    let pooled: Vec<f32> = gap.forward(x.clone()).into_data().try_to_vec().unwrap();
    let cells: Vec<f32> = grid.forward(x).into_data().try_to_vec().unwrap();
    assert_eq!(cells.len(), 2 * 256 * 6);
    let mut spread = 0.0f32;
    for (i, chunk) in cells.chunks_exact(6).enumerate() {
        // Channel-major: six consecutive values are one channel's cells.
        let mean = chunk.iter().sum::<f32>() / 6.0;
        assert!(
            (mean - pooled[i]).abs() < 1e-5,
            "channel {i}: {mean} vs {}",
            pooled[i]
        );
        spread += chunk.iter().map(|v| (v - mean).abs()).sum::<f32>();
    }
    assert!(spread > 1.0, "cells differ: the grid keeps where features fired");
}
