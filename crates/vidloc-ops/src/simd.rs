//! Runtime dispatch of the hand-written elementwise and stencil loops to AVX2.
//!
//! Why: the workspace compiles for baseline x86-64, so the loops the compiler vectorises
//! (depthwise convolution taps, BatchNorm sweeps, the convolutions' output pass) ran as 128-bit
//! SSE, while gemm picks wider instructions at run time. Under single-thread `perf` on
//! EfficientNet-Lite0's training step the depthwise taps alone (`mulps`/`addps` on `xmm`) held
//! ≈ 18 % of the samples. pulp (the SIMD crate under gemm) is built here with only its AVX-512
//! level, which this project's 2-core AVX2 machine lacks, and enabling its AVX2 level would
//! rebuild gemm and burn; [`multiversion!`] is the few lines that level would have been.
//!
//! Only AVX2 (not FMA) is enabled: the compiler never fuses `a·b + c` on its own, so results
//! are bit-identical whichever copy runs.

/// Defines a function compiled twice — for baseline x86-64 and with AVX2 — that runs the AVX2
/// copy when the CPU has it (one cached feature check per call). The body is inlined into both
/// copies, so it should call only `#[inline(always)]` helpers in its hot loops.
macro_rules! multiversion {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn body($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                #[target_feature(enable = "avx2")]
                fn with_avx2($($arg: $ty),*) $(-> $ret)? {
                    body($($arg),*)
                }
                #[allow(unsafe_code)]
                // SAFETY: `with_avx2` only requires the CPU to support AVX2, detected just above.
                return unsafe { with_avx2($($arg),*) };
            }
            body($($arg),*)
        }
    };
}
pub(crate) use multiversion;

#[cfg(test)]
mod tests {
    /// A sum of products the compiler vectorises.
    #[inline(always)]
    fn sum_of_products(a: &[f32]) -> f32 {
        let mut acc = [0.0f32; 16];
        for chunk in a.chunks_exact(16) {
            for i in 0..16 {
                acc[i] += chunk[i] * 1.5 + 0.25;
            }
        }
        acc.iter().sum::<f32>()
    }

    multiversion! {
        fn dispatched(a: &[f32]) -> f32 {
            sum_of_products(a)
        }
    }

    /// Both copies give the same bits (no fused multiply-add in either).
    #[test]
    fn the_dispatched_copy_equals_the_baseline_one() {
        let a: Vec<f32> = (0..1000).map(|i| (i as f32 * 0.37).sin()).collect();
        assert_eq!(dispatched(&a).to_bits(), sum_of_products(&a).to_bits());
    }
}
