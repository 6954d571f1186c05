//! bench.py's BiLSTM workloads on [`FusedBiLstm`]: input 1024 or 256 → hidden 256 per direction,
//! batch 4, T = 20 and 200; forward without autodiff, and forward + backward of the mean squared
//! output with respect to the weights and the input.

use burn::tensor::{Device, Distribution, Tensor};

use super::{BenchResult, BenchSettings, time_workload};
use crate::lstm::FusedBiLstmConfig;

const BATCH: usize = 4;
const HIDDEN: usize = 256;

pub fn bilstm(settings: &BenchSettings, device: &Device, report: &mut dyn FnMut(&BenchResult)) {
    let plain = device.clone();
    plain.seed(0);
    let train = plain.clone().autodiff();
    for d_input in [1024, 256] {
        let cfg = FusedBiLstmConfig {
            d_input,
            d_hidden: HIDDEN,
        };
        let lstm = cfg.init(&plain);
        let lstm_ad = cfg.init(&train);
        for time in [20, 200] {
            let x = Tensor::<3>::random([BATCH, time, d_input], Distribution::Normal(0.0, 1.0), &plain);
            let name = format!("bilstm_in{d_input}_T{time}");
            report(&time_workload(
                &format!("{name}_fwd"),
                BATCH,
                settings.reps,
                2,
                || {
                    let _ = lstm.forward(x.clone()).into_data();
                },
            ));
            let xg = Tensor::<3>::from_data(x.to_data(), &train).require_grad();
            report(&time_workload(
                &format!("{name}_fwdbwd"),
                BATCH,
                settings.reps,
                2,
                || {
                    let grads = lstm_ad.forward(xg.clone()).square().mean().backward();
                    drop(grads);
                    // A no-op on eager Flex; on a GPU it waits for the backward pass.
                    train.sync().expect("bench backward failed on the device");
                },
            ));
        }
    }
}
