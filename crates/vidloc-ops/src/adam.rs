//! burn's Adam, computed as one pass over each parameter's buffers on Flex, on all cores.
//!
//! Why: burn's Adam is a dozen whole-tensor operations per parameter (scale, add, square, sqrt,
//! divide…), each a single-threaded pass over memory on Flex. In a VidLoc head's training epoch
//! they ran on the main thread while both rayon workers waited: the main thread held 20 % of the
//! epoch's samples under `perf` (burn's `scalar_op` alone 3.9 %), about a third of its wall time.
//!
//! Same arithmetic in the same order, element by element, as `burn::optim::Adam` (f32, no fused
//! multiply-add), so the parameters and moments are bit-identical to burn's (a test checks it) and
//! the optimiser state is burn's own [`AdamState`] (checkpoints are unchanged). Anything the pass
//! does not cover (another device or dtype, AMSGrad) takes burn's Adam.

use burn::backend::Flex;
use burn::optim::{Adam, AdamConfig, AdamState, AdaptiveMomentumState, Optimizer};
use burn::tensor::{DType, Device, Tensor};
use rayon::prelude::*;

use crate::flex_buffers::{contiguous, f32s, flex};
use crate::simd;

/// Elements per parallel task.
const CHUNK: usize = 16 * 1024;

/// burn's Adam (the configuration of `config`, without weight decay or AMSGrad) with a fused
/// Flex step.
#[derive(Clone)]
pub struct FusedAdam {
    beta_1: f32,
    beta_2: f32,
    epsilon: f32,
    /// burn's own, for what the fused pass does not cover.
    reference: Adam,
}

impl FusedAdam {
    /// Adam with betas 0.9 and 0.999 (burn's and PyTorch's defaults) and `epsilon`.
    pub fn new(epsilon: f32) -> FusedAdam {
        let (beta_1, beta_2) = (0.9, 0.999);
        FusedAdam {
            beta_1,
            beta_2,
            epsilon,
            reference: AdamConfig::new()
                .with_beta_1(beta_1)
                .with_beta_2(beta_2)
                .with_epsilon(epsilon)
                .build(),
        }
    }

    fn fused<const D: usize>(
        &self,
        lr: f64,
        tensor: &Tensor<D>,
        grad: &Tensor<D>,
        state: &Option<AdamState<D>>,
    ) -> Option<(Tensor<D>, AdamState<D>)> {
        if tensor.dtype() != DType::F32 || grad.dtype() != DType::F32 {
            return None;
        }
        let flex_of = |t: &Tensor<D>| {
            t.clone()
                .try_into_primitive::<Flex>()
                .ok()
                .map(|t| contiguous(&t))
        };
        let (p, g) = (flex_of(tensor)?, flex_of(grad)?);
        let (time, moments) = match state {
            Some(s) if s.momentum.max_moment_2.is_some() => return None,
            Some(s) => (
                s.momentum.time + 1,
                Some((flex_of(&s.momentum.moment_1)?, flex_of(&s.momentum.moment_2)?)),
            ),
            None => (1, None),
        };
        let (p, g) = (f32s(&p), f32s(&g));
        let n = p.len();
        let previous = moments.as_ref().map(|(m, v)| (f32s(m), f32s(v)));
        if g.len() != n || previous.is_some_and(|(m, v)| m.len() != n || v.len() != n) {
            return None;
        }
        // The scalars exactly as burn computes them.
        let t = time as i32;
        let bias_correction2_sqrt = (1.0 - self.beta_2.powi(t)).sqrt();
        let scalars = Scalars {
            b1: self.beta_1,
            b2: self.beta_2,
            factor_1: 1.0 - self.beta_1,
            factor_2: 1.0 - self.beta_2,
            combined_factor: bias_correction2_sqrt / (1.0 - self.beta_1.powi(t)),
            epsilon: self.epsilon * bias_correction2_sqrt,
            lr: lr as f32,
        };

        let mut p_out = vec![0.0f32; n];
        let mut m_out = vec![0.0f32; n];
        let mut v_out = vec![0.0f32; n];
        p_out
            .par_chunks_mut(CHUNK)
            .zip(m_out.par_chunks_mut(CHUNK))
            .zip(v_out.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((p_out, m_out), v_out))| {
                let range = c * CHUNK..c * CHUNK + p_out.len();
                let previous = previous.map(|(m, v)| (&m[range.clone()], &v[range.clone()]));
                let out = Outputs {
                    p: p_out,
                    m: m_out,
                    v: v_out,
                };
                adam_chunk(&p[range.clone()], &g[range], previous, out, &scalars);
            });
        let shape = tensor.dims();
        let make = |values: Vec<f32>| Tensor::<D>::from_primitive::<Flex>(flex(values, shape));
        let state = AdamState::new(AdaptiveMomentumState::new(time, make(m_out), make(v_out)));
        Some((make(p_out), state))
    }
}

/// The step's scalars, as burn computes them.
struct Scalars {
    b1: f32,
    b2: f32,
    factor_1: f32,
    factor_2: f32,
    combined_factor: f32,
    epsilon: f32,
    lr: f32,
}

/// One chunk's new parameters and moments.
struct Outputs<'a> {
    p: &'a mut [f32],
    m: &'a mut [f32],
    v: &'a mut [f32],
}

simd::multiversion! {
    /// burn's Adam element by element: `m ← β₁m + (1−β₁)g`, `v ← β₂v + (1−β₂)g²` (without the
    /// previous terms on the first step), `p ← p − lr·(m·c)/(√v + ε′)`.
    fn adam_chunk(p: &[f32], g: &[f32], previous: Option<(&[f32], &[f32])>, out: Outputs<'_>, s: &Scalars) {
        let n = p.len();
        let (p, g) = (&p[..n], &g[..n]);
        let (p_out, m_out, v_out) = (&mut out.p[..n], &mut out.m[..n], &mut out.v[..n]);
        match previous {
            Some((m_prev, v_prev)) => {
                let (m_prev, v_prev) = (&m_prev[..n], &v_prev[..n]);
                for i in 0..n {
                    let gi = g[i];
                    let m = m_prev[i] * s.b1 + gi * s.factor_1;
                    let v = v_prev[i] * s.b2 + (gi * gi) * s.factor_2;
                    m_out[i] = m;
                    v_out[i] = v;
                    p_out[i] = updated(p[i], m, v, s);
                }
            }
            None => {
                for i in 0..n {
                    let gi = g[i];
                    let m = gi * s.factor_1;
                    let v = (gi * gi) * s.factor_2;
                    m_out[i] = m;
                    v_out[i] = v;
                    p_out[i] = updated(p[i], m, v, s);
                }
            }
        }
    }
}

/// `p − lr·(m·c)/(√v + ε′)`, burn's last step.
#[inline(always)]
fn updated(p: f32, m: f32, v: f32, s: &Scalars) -> f32 {
    p - ((m * s.combined_factor) / (v.sqrt() + s.epsilon)) * s.lr
}

impl Optimizer for FusedAdam {
    type State<const D: usize> = AdamState<D>;

    fn step<const D: usize>(
        &self,
        lr: f64,
        tensor: Tensor<D>,
        grad: Tensor<D>,
        state: Option<Self::State<D>>,
    ) -> (Tensor<D>, Option<Self::State<D>>) {
        match self.fused(lr, &tensor, &grad, &state) {
            Some((tensor, state)) => (tensor, Some(state)),
            None => self.reference.step(lr, tensor, grad, state),
        }
    }

    fn to_device<const D: usize>(state: Self::State<D>, device: &Device) -> Self::State<D> {
        <Adam as Optimizer>::to_device(state, device)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::Distribution;

    use super::*;

    /// Three steps of both optimisers from the same start: parameters and both moments agree bit
    /// for bit, for a tensor that spans several parallel chunks.
    #[test]
    fn the_fused_step_is_bit_identical_to_burns_adam() {
        let device = Device::flex();
        let shape = [3, CHUNK + 77];
        let ours = FusedAdam::new(1e-8);
        let burns = AdamConfig::new().with_epsilon(1e-8).build();
        let start = Tensor::<2>::random(shape, Distribution::Normal(0.0, 1.0), &device);
        let (mut p_ours, mut p_burn) = (start.clone(), start);
        let (mut s_ours, mut s_burn) = (None, None);
        for step in 0..3 {
            let grad = Tensor::<2>::random(shape, Distribution::Normal(0.0, 0.1 + step as f64), &device);
            assert!(
                ours.fused(1e-3, &p_ours, &grad, &s_ours).is_some(),
                "the fused pass applies"
            );
            (p_ours, s_ours) = ours.step(1e-3, p_ours, grad.clone(), s_ours);
            (p_burn, s_burn) = burns.step(1e-3, p_burn, grad, s_burn);
            let bits = |t: &Tensor<2>| -> Vec<u32> {
                t.clone().into_data().iter::<f32>().map(f32::to_bits).collect()
            };
            assert_eq!(bits(&p_ours), bits(&p_burn), "parameters after step {step}");
            let (a, b) = (s_ours.as_ref().unwrap(), s_burn.as_ref().unwrap());
            assert_eq!(a.momentum.time, b.momentum.time);
            assert_eq!(
                bits(&a.momentum.moment_1),
                bits(&b.momentum.moment_1),
                "first moment"
            );
            assert_eq!(
                bits(&a.momentum.moment_2),
                bits(&b.momentum.moment_2),
                "second moment"
            );
        }
    }
}
