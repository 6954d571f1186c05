//! BatchNorm (with the ReLU or ReLU6 that follows it, when there is one) as one hand-written operation on
//! the Flex (CPU) backend: [`kernel`]'s sweeps, wired into burn like [`crate::lstm`]'s recurrence.
//!
//! Why: burn's generic train-mode `batch_norm_train` (and its backward) run a dozen transposes,
//! reshapes and reductions over every activation, and a separate ReLU adds a pass and a graph
//! node of its own; on a CPU those sweeps, not the convolutions, dominated a GoogLeNet training
//! step (EfficientNet's ReLU6, burn's clamp through `mask_fill`, held a third of its training
//! step under single-thread `perf`). Eval mode is one elementwise pass here instead of burn's five.
//!
//! [`forward`] takes the same decisions as `burn::nn::BatchNorm::forward`: batch statistics when
//! the input is on an autodiff device and the layer's `training` flag is set (then the running
//! statistics are updated exactly as burn does, with the biased batch variance), running
//! statistics otherwise. With autodiff the op is one graph node whose backward step
//! ([`kernel::backward`]) registers the gradients of the input, `gamma` and `beta`, so they flow
//! on to the convolution's weights and the BatchNorm parameters. It returns `None` — and the
//! caller runs burn's `BatchNorm` — on any other device or dtype, for a frozen (non-training)
//! BatchNorm on an autodiff device, or for a mix of autodiff and plain tensors.

mod kernel;

use burn::backend::Flex;
use burn::backend::flex::FlexTensor;
use burn::nn::BatchNorm;
use burn::tensor::{DType, Tensor, TensorData};

use crate::flex_buffers::{contiguous, f32s, flex};
use crate::flex_op::{self, FlexOp};
pub use kernel::Clamp;
use kernel::{Planes, Stats};

/// `bn` then `clamp(·, low, high)` on Flex, or `None` where the fused op does not apply.
///
/// - `x`: `[N, C, H, W]`, the convolution's output
/// - returns `[N, C, H, W]`
pub fn forward(bn: &BatchNorm, x: &Tensor<4>, clamp: Clamp) -> Option<Tensor<4>> {
    if x.dtype() != DType::F32 {
        return None;
    }
    if !x.device().is_autodiff() {
        eval_plain(bn, x, clamp)
    } else if bn.training.is_enabled() {
        train(bn, x, clamp)
    } else {
        None
    }
}

/// Eval-mode BatchNorm as its per-channel affine map `y = x·scale + shift` (running
/// statistics), for folding into the preceding convolution; `None` for a non-f32 layer.
pub fn eval_affine(bn: &BatchNorm) -> Option<(Vec<f32>, Vec<f32>)> {
    let values = |t: Tensor<1>| {
        (t.dtype() == DType::F32)
            .then(|| t.into_data().try_to_vec::<f32>().ok())
            .flatten()
    };
    let gamma = values(bn.gamma.val())?;
    let beta = values(bn.beta.val())?;
    let mean = values(bn.running_mean.value())?;
    let var = values(bn.running_var.value())?;
    let lengths = [beta.len(), mean.len(), var.len()];
    if lengths.iter().any(|&l| l != gamma.len()) {
        return None;
    }
    Some(kernel::affine_coefficients(
        &gamma, &beta, &mean, &var, bn.epsilon,
    ))
}

/// Running statistics on plain Flex: one pass of `x·scale + shift`.
fn eval_plain(bn: &BatchNorm, x: &Tensor<4>, clamp: Clamp) -> Option<Tensor<4>> {
    let primitive = x.clone().try_into_primitive::<Flex>().ok()?;
    let (dims, shape) = planes_of(&primitive)?;
    let gamma = channel_values(bn.gamma.val(), dims)?;
    let beta = channel_values(bn.beta.val(), dims)?;
    let mean = channel_values(bn.running_mean.value(), dims)?;
    let var = channel_values(bn.running_var.value(), dims)?;
    let (scale, shift) = kernel::affine_coefficients(&gamma, &beta, &mean, &var, bn.epsilon);
    let input = contiguous(&primitive);
    let output = kernel::apply(f32s(&input), dims, &scale, &shift, clamp);
    Some(Tensor::from_primitive::<Flex>(flex(output, shape)))
}

/// Batch statistics on Flex with autodiff (checkpointing strategy `C`): one tracked op, then the
/// running-statistics update.
fn train(bn: &BatchNorm, x: &Tensor<4>, clamp: Clamp) -> Option<Tensor<4>> {
    let (gamma, beta) = (bn.gamma.val(), bn.beta.val());
    let [batch, channels, h, w] = x.dims();
    let fits = batch * channels * h * w > 0 && gamma.dims() == [channels] && beta.dims() == [channels];
    if !fits {
        return None;
    }
    let op = TrainBatchNorm {
        epsilon: bn.epsilon,
        clamp,
    };
    let (output, (mean, var)) = flex_op::apply_tracked(&op, &(x, &gamma, &beta))?;
    update_running_stats(bn, x, mean, var);
    Some(output)
}

/// The train-mode BatchNorm (batch statistics) and clamp: parents are `[x, γ, β]`; the batch
/// mean and variance come back for the running statistics.
struct TrainBatchNorm {
    epsilon: f64,
    clamp: Clamp,
}

impl FlexOp<3> for TrainBatchNorm {
    type Tape = Tape;
    type Extra = (Vec<f32>, Vec<f32>);

    fn forward(
        &self,
        [x, gamma, beta]: [&FlexTensor; 3],
        keep_tape: bool,
    ) -> (FlexTensor, Option<Tape>, Self::Extra) {
        let shape = x.layout().shape();
        let shape = [shape[0], shape[1], shape[2], shape[3]];
        let dims = Planes {
            batch: shape[0],
            channels: shape[1],
            plane: shape[2] * shape[3],
        };
        let gamma = f32s(&contiguous(gamma)).to_vec();
        let beta = f32s(&contiguous(beta)).to_vec();
        let input = contiguous(x);
        let (mean, var) = kernel::channel_stats(f32s(&input), dims);
        let (scale, shift) = kernel::affine_coefficients(&gamma, &beta, &mean, &var, self.epsilon);
        let output = flex(
            kernel::apply(f32s(&input), dims, &scale, &shift, self.clamp),
            shape,
        );
        let tape = keep_tape.then(|| Tape {
            input,
            dims,
            stats: Stats {
                mean: mean.clone(),
                inv_std: var
                    .iter()
                    .map(|&v| 1.0 / (v + self.epsilon as f32).sqrt())
                    .collect(),
                gamma,
                scale,
                shift,
                clamp: self.clamp,
            },
        });
        (output, tape, (mean, var))
    }

    fn backward(
        tape: &Tape,
        grad_output: &FlexTensor,
        [x, gamma, beta]: [bool; 3],
    ) -> [Option<FlexTensor>; 3] {
        let grad_output = contiguous(grad_output);
        let channels = tape.dims.channels;
        let (grad_x, grad_gamma, grad_beta) =
            kernel::backward(f32s(&tape.input), f32s(&grad_output), tape.dims, &tape.stats, x);
        let shape = tape.input.layout().shape();
        [
            grad_x.map(|g| flex(g, [shape[0], shape[1], shape[2], shape[3]])),
            gamma.then(|| flex(grad_gamma, [channels])),
            beta.then(|| flex(grad_beta, [channels])),
        ]
    }
}

fn update_running_stats(bn: &BatchNorm, x: &Tensor<4>, mean: Vec<f32>, var: Vec<f32>) {
    let device = x.device();
    let momentum = bn.momentum;
    let blend = |running: Tensor<1>, batch: Vec<f32>| {
        let channels = batch.len();
        let batch = Tensor::<1>::from_data(TensorData::new(batch, [channels]), &device);
        running
            .to_device(&device)
            .mul_scalar(1.0 - momentum)
            .add(batch.mul_scalar(momentum))
            .detach()
    };
    bn.running_mean.update(blend(bn.running_mean.value_sync(), mean));
    bn.running_var.update(blend(bn.running_var.value_sync(), var));
}

/// The kernel's view of an `[N, C, H, W]` f32 tensor with no empty dimension, and its shape.
fn planes_of(x: &FlexTensor) -> Option<(Planes, [usize; 4])> {
    let shape = x.layout().shape();
    if shape.num_dims() != 4 || x.dtype() != DType::F32 {
        return None;
    }
    let shape = [shape[0], shape[1], shape[2], shape[3]];
    let dims = Planes {
        batch: shape[0],
        channels: shape[1],
        plane: shape[2] * shape[3],
    };
    (dims.batch * dims.channels * dims.plane > 0).then_some((dims, shape))
}

/// The values of a per-channel f32 vector (`[C]`), or `None` when its length is not `C`.
fn channel_values(values: Tensor<1>, dims: Planes) -> Option<Vec<f32>> {
    if values.dtype() != DType::F32 || values.dims() != [dims.channels] {
        return None;
    }
    values.into_data().try_to_vec::<f32>().ok()
}

/// What the forward pass keeps for the backward one: the (contiguous) input and the statistics.
struct Tape {
    input: FlexTensor,
    dims: Planes,
    stats: Stats,
}

#[cfg(test)]
mod tests {
    use burn::module::Param;
    use burn::nn::BatchNormConfig;
    use burn::tensor::Device;
    use burn::tensor::activation::{relu, relu6};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// Seeded normal-ish values `offset + spread·u`, `u` uniform in `[-1, 1)`.
    fn values(rng: &mut ChaCha8Rng, len: usize, offset: f32, spread: f32) -> Vec<f32> {
        (0..len)
            .map(|_| offset + spread * rng.random_range(-1.0f32..1.0))
            .collect()
    }

    /// A BatchNorm (eps 1e-3, momentum 0.1, like the backbones') with seeded parameters and
    /// running statistics; built twice from the same seed so the two copies share no state.
    fn batch_norm(seed: u64, channels: usize, device: &Device) -> BatchNorm {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let vector = |v: Vec<f32>| Tensor::<1>::from_data(TensorData::new(v, [channels]), device);
        let mut bn = BatchNormConfig::new(channels)
            .with_epsilon(1e-3)
            .with_momentum(0.1)
            .init(device);
        bn.gamma = Param::from_tensor(vector(values(&mut rng, channels, 1.0, 0.5)));
        bn.beta = Param::from_tensor(vector(values(&mut rng, channels, 0.0, 0.5)));
        bn.running_mean
            .update(vector(values(&mut rng, channels, 0.5, 1.0)));
        bn.running_var
            .update(vector(values(&mut rng, channels, 1.5, 1.0)));
        bn
    }

    fn close(what: &str, got: Tensor<1>, want: Tensor<1>) {
        let got = got.into_data().try_to_vec::<f32>().unwrap();
        let want = want.into_data().try_to_vec::<f32>().unwrap();
        assert_eq!(got.len(), want.len(), "{what}: lengths");
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!(
                (g - w).abs() <= 1e-4 * (1.0 + w.abs()),
                "{what}[{i}]: fused {g}, burn {w}"
            );
        }
    }

    fn flat(t: Tensor<4>) -> Tensor<1> {
        t.flatten(0, 3)
    }

    /// The clamps the fused op takes, with burn's equivalent: none, ReLU, ReLU6, and a narrow
    /// band so both bounds are crossed often.
    type BurnActivation = fn(Tensor<4>) -> Tensor<4>;
    const ACTIVATIONS: [(&str, Clamp, BurnActivation); 4] = [
        ("none", (f32::NEG_INFINITY, f32::INFINITY), |y| y),
        ("relu", (0.0, f32::INFINITY), relu),
        ("relu6", (0.0, 6.0), relu6),
        ("clamp(-0.5, 0.8)", (-0.5, 0.8), |y| y.clamp(-0.5, 0.8)),
    ];

    /// `[N, C, H, W]` cases: N = 1, odd spatial sizes, planes shorter and longer than a lane run.
    const SHAPES: [[usize; 4]; 4] = [[1, 3, 5, 7], [2, 4, 3, 3], [3, 5, 1, 1], [2, 6, 9, 11]];

    /// Train mode: output, gradients of input, gamma and beta, and the running statistics after
    /// the step, all against burn's `BatchNorm` (+ its activation).
    #[test]
    fn train_mode_matches_burn_batch_norm() {
        let device = Device::flex().autodiff();
        for (case, shape) in SHAPES.into_iter().enumerate() {
            for (activation, clamp, burn_activation) in ACTIVATIONS {
                let seed = 100 + case as u64;
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let len = shape.iter().product();
                let x_data = TensorData::new(values(&mut rng, len, 2.0, 3.0), shape);
                let weights =
                    Tensor::<4>::from_data(TensorData::new(values(&mut rng, len, 0.0, 1.0), shape), &device);
                let run = |fused: bool| {
                    let bn = batch_norm(seed, shape[1], &device);
                    let x = Tensor::<4>::from_data(x_data.clone(), &device).require_grad();
                    let y = if fused {
                        forward(&bn, &x, clamp).expect("the fused op applies")
                    } else {
                        let y = bn.forward(x.clone());
                        burn_activation(y)
                    };
                    let grads = (y.clone() * weights.clone()).sum().backward();
                    let grad_x = x.grad(&grads).expect("input gradient");
                    let grad_gamma = bn.gamma.val().grad(&grads).expect("gamma gradient");
                    let grad_beta = bn.beta.val().grad(&grads).expect("beta gradient");
                    let outputs = [flat(y), flat(grad_x), grad_gamma, grad_beta];
                    (outputs, bn.running_mean.value(), bn.running_var.value())
                };
                let (fused, fused_mean, fused_var) = run(true);
                let (burn, burn_mean, burn_var) = run(false);
                let names = ["output", "grad input", "grad gamma", "grad beta"];
                for ((name, got), want) in names.iter().zip(fused).zip(burn) {
                    close(&format!("{shape:?} {activation} {name}"), got, want);
                }
                close(&format!("{shape:?} running mean"), fused_mean, burn_mean);
                close(&format!("{shape:?} running var"), fused_var, burn_var);
            }
        }
    }

    /// Eval mode on plain Flex: the one-pass affine map equals burn's running-statistics path.
    #[test]
    fn eval_mode_matches_burn_batch_norm() {
        let device = Device::flex();
        for (case, shape) in SHAPES.into_iter().enumerate() {
            let seed = 200 + case as u64;
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let len = shape.iter().product();
            let x = Tensor::<4>::from_data(TensorData::new(values(&mut rng, len, 1.0, 2.0), shape), &device);
            let bn = batch_norm(seed, shape[1], &device);
            for (activation, clamp, burn_activation) in ACTIVATIONS {
                let fused = forward(&bn, &x, clamp).expect("the fused op applies");
                let burn = bn.forward(x.clone());
                let burn = burn_activation(burn);
                close(&format!("{shape:?} {activation}"), flat(fused), flat(burn));
            }
        }
    }

    /// A frozen BatchNorm on an autodiff device keeps burn's inference path (and its state).
    #[test]
    fn frozen_batch_norm_on_autodiff_falls_back() {
        let device = Device::flex().autodiff();
        let mut bn = batch_norm(1, 3, &device);
        bn.training = bn.training.with_value(false);
        let x = Tensor::<4>::ones([1, 3, 2, 2], &device);
        assert!(forward(&bn, &x, (0.0, f32::INFINITY)).is_none());
    }
}
