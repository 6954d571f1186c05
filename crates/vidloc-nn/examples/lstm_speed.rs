//! Times the fused BiLSTM against burn's stock `BiLstm` on bench.py's workloads (batch 4, hidden
//! 256 per direction, input 1024 or 256, T = 20 or 200): forward without autodiff, and forward +
//! backward of `mean(out²)`. Median of REPS (default 5) runs after 2 warm-ups, milliseconds.
//!
//! `cargo run --release -p vidloc-nn --example lstm_speed`; compare with
//! `/work/torchenv/bin/python /work/shared/peer-bench/bench.py lstm`.

use std::time::Instant;

use burn::nn::{BiLstm, BiLstmConfig};
use burn::prelude::*;
use burn::tensor::Distribution;
use vidloc_nn::lstm::{FusedBiLstm, FusedBiLstmConfig};

fn median_ms(reps: usize, mut f: impl FnMut()) -> f64 {
    for _ in 0..2 {
        f();
    }
    let mut times: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[reps / 2]
}

fn main() {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let plain = Device::flex();
    plain.seed(0);
    let train = plain.clone().autodiff();
    println!(
        "{:<26} {:>12} {:>12} {:>8}",
        "workload", "fused ms", "stock ms", "speed-up"
    );
    for d_input in [1024, 256] {
        let cfg = FusedBiLstmConfig {
            d_input,
            d_hidden: 256,
        };
        let (fused, fused_ad): (FusedBiLstm, FusedBiLstm) = (cfg.init(&plain), cfg.init(&train));
        let stock_cfg = BiLstmConfig::new(d_input, 256, true);
        let (stock, stock_ad): (BiLstm, BiLstm) = (stock_cfg.init(&plain), stock_cfg.init(&train));
        for time in [20, 200] {
            let x = Tensor::<3>::random([4, time, d_input], Distribution::Normal(0.0, 1.0), &plain);
            let xg = Tensor::<3>::random([4, time, d_input], Distribution::Normal(0.0, 1.0), &train)
                .require_grad();
            let name = format!("bilstm_in{d_input}_T{time}");
            let f = median_ms(reps, || {
                let _ = fused.forward(x.clone()).into_data();
            });
            let s = median_ms(reps, || {
                let _ = stock.forward(x.clone(), None).0.into_data();
            });
            println!(
                "{:<26} {f:>12.2} {s:>12.2} {:>7.2}x",
                format!("{name}_fwd"),
                s / f
            );
            let f = median_ms(reps, || {
                let _ = fused_ad.forward(xg.clone()).square().mean().backward();
            });
            let s = median_ms(reps, || {
                let _ = stock_ad.forward(xg.clone(), None).0.square().mean().backward();
            });
            println!(
                "{:<26} {f:>12.2} {s:>12.2} {:>7.2}x",
                format!("{name}_fwdbwd"),
                s / f
            );
        }
    }
}
