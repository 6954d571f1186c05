//! The convolutional workloads of bench.py's `conv_workloads`: eval-mode forward at the full
//! batch and at batch 1 (no autodiff), then a train step (train-mode BatchNorm, loss = mean of
//! squared features, Adam lr 1e-4) at the full batch.

use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Distribution, Tensor};

use super::{BenchResult, BenchSettings, time_workload};
use crate::backbone::{Backbone, BackboneConfig, BackboneKind};
use crate::train::FusedAdam;

const SEED: u64 = 0;
const LEARNING_RATE: f64 = 1e-4;

/// Blocks until the result exists (Flex is eager; reading back is a cheap, explicit barrier).
fn sync(features: Tensor<2>) {
    let _ = features.into_data();
}

fn conv_workloads(
    name: &str,
    kind: BackboneKind,
    shape: [usize; 4],
    reps: usize,
    train_reps: usize,
    device: &Device,
    report: &mut dyn FnMut(&BenchResult),
) {
    let cfg = BackboneConfig {
        kind,
        in_channels: shape[1],
    };
    let plain = device.clone();
    plain.seed(SEED);
    let x = Tensor::<4>::random(shape, Distribution::Normal(0.0, 1.0), &plain);
    let model = Backbone::new(&cfg, &plain);
    let batch = shape[0];
    report(&time_workload(
        &format!("{name}_fwd_b{batch}"),
        batch,
        reps,
        2,
        || sync(model.forward(x.clone())),
    ));
    let x1 = x.clone().narrow(0, 0, 1);
    report(&time_workload(&format!("{name}_fwd_b1"), 1, reps, 2, || {
        sync(model.forward(x1.clone()))
    }));

    let train = plain.clone().autodiff();
    let mut model = Some(Backbone::new(&cfg, &train));
    let xt = x.to_device(&train);
    // The training loop's Adam (burn's arithmetic, one fused pass), at burn's default epsilon.
    let mut optimizer = ModuleOptimizer::from(FusedAdam::new(1e-5));
    let mut step = || {
        let m = model.take().expect("model present between steps");
        let loss = m.forward(xt.clone()).square().mean();
        let grads = GradientsParams::from_grads(loss.backward(), &m);
        model = Some(optimizer.step(LEARNING_RATE, m, grads));
        // A no-op on eager Flex; on a GPU it waits for the queued step.
        train.sync().expect("bench train step failed on the device");
    };
    report(&time_workload(
        &format!("{name}_train_b{batch}"),
        batch,
        train_reps,
        1,
        &mut step,
    ));
}

/// `smallcnn_fwd_b32`, `smallcnn_fwd_b1`, `smallcnn_train_b32` at 3×96×96.
pub fn small_cnn(settings: &BenchSettings, device: &Device, report: &mut dyn FnMut(&BenchResult)) {
    conv_workloads(
        "smallcnn",
        BackboneKind::Small,
        [32, 3, 96, 96],
        settings.reps,
        settings.reps,
        device,
        report,
    );
}

/// `googlenet_fwd_b8`, `googlenet_fwd_b1`, `googlenet_train_b8` at 3×224×224.
pub fn googlenet(settings: &BenchSettings, device: &Device, report: &mut dyn FnMut(&BenchResult)) {
    conv_workloads(
        "googlenet",
        BackboneKind::GoogLeNet {
            width_multiplier: 1.0,
        },
        [8, 3, 224, 224],
        settings.reps,
        settings.large_train_reps,
        device,
        report,
    );
}

/// `efficientnet_lite0_fwd_b8`, `_fwd_b1`, `_train_b8` at 3×224×224 (bench.py's
/// `EfficientNetLite0Features`: the 1280 pooled features, no classifier).
pub fn efficientnet(settings: &BenchSettings, device: &Device, report: &mut dyn FnMut(&BenchResult)) {
    conv_workloads(
        "efficientnet_lite0",
        BackboneKind::EfficientNetLite0,
        [8, 3, 224, 224],
        settings.reps,
        settings.large_train_reps,
        device,
        report,
    );
}
