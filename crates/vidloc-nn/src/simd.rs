//! Runtime dispatch of the hand-written elementwise and stencil loops to AVX2.
//!
//! Why: the workspace compiles for baseline x86-64, so the loops the compiler vectorises
//! (depthwise convolution taps, BatchNorm sweeps, the convolutions' output pass) ran as 128-bit
//! SSE, while gemm picks wider instructions at run time. Under single-thread `perf` on
//! EfficientNet-Lite0's training step the depthwise taps alone (`mulps`/`addps` on `xmm`) held
//! ≈ 18 % of the samples. pulp (the SIMD crate under gemm) is built here with only its AVX-512
//! level, which this project's 2-core AVX2 machine lacks, and enabling its AVX2 level would
//! rebuild gemm and burn; this module is the few lines that level would have been.
//!
//! Only AVX2 (not FMA) is enabled: the compiler never fuses `a·b + c` on its own, so results
//! are bit-identical whichever path runs.

/// Runs `f` compiled for AVX2 when the CPU has it (checked once per call: one cached load),
/// else as it is. `f` should be a closure over `#[inline(always)]` loops so that they are
/// compiled inside the AVX2 function.
#[inline(always)]
pub(crate) fn dispatch<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[target_feature(enable = "avx2")]
        fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
            f()
        }
        #[allow(unsafe_code)]
        // SAFETY: `with_avx2` only requires the CPU to support AVX2, detected just above.
        return unsafe { with_avx2(f) };
    }
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Both paths give the same value (no fused multiply-add on either).
    #[test]
    fn the_dispatched_loop_equals_the_plain_one() {
        let a: Vec<f32> = (0..1000).map(|i| (i as f32 * 0.37).sin()).collect();
        let sum = |a: &[f32]| {
            let mut acc = [0.0f32; 16];
            for chunk in a.chunks_exact(16) {
                for i in 0..16 {
                    acc[i] += chunk[i] * 1.5 + 0.25;
                }
            }
            acc.iter().sum::<f32>()
        };
        assert_eq!(dispatch(|| sum(&a)).to_bits(), sum(&a).to_bits());
    }
}
