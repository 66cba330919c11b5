//! Wider vector instructions for the hot loops, chosen at run time.
//!
//! The crate is built for the baseline x86-64 target (SSE2), where the
//! branch-free [`crate::fastmath`] `exp`/`ln` run two lanes at a time at
//! best. [`wide`] runs a closure inside a function compiled with AVX2
//! enabled when the CPU has it, so the closure's loops — inlined there —
//! are vectorised four lanes wide. The code is the same; only the
//! instruction selection changes. Rust does not contract `a·b + c` into
//! fused multiply-adds, and AVX2 performs the same IEEE operations as SSE2,
//! so the results are bit-identical on both paths (tested).
//!
//! Measured: Phong `eval_batch` (mirror lobe) on 1M pairs, 60 → 113 M
//! samples/s against commit f51b6c9 (`cargo bench --bench models`; README
//! "Measured numbers").

// The crate denies `unsafe`; this module's one block is the exception.
#![allow(unsafe_code)]

/// Independent f64 lanes of the hot loops' sums: one AVX2 register (two
/// SSE2 ones), so that a loop over the lanes of a group of rows becomes
/// one vector operation per sum.
pub(crate) const LANES: usize = 4;

/// Runs `f`, compiled with AVX2 where the CPU supports it. `f` must be
/// marked `#[inline(always)]` (or be small enough to inline) for its body
/// to be compiled with the wider instructions.
#[inline(always)]
pub fn wide<R>(f: impl FnOnce() -> R) -> R {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: `with_avx2` only requires the CPU to support AVX2,
            // which was detected just above.
            return unsafe { with_avx2(f) };
        }
    }
    f()
}

/// `f()` compiled with AVX2 enabled.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn with_avx2<R>(f: impl FnOnce() -> R) -> R {
    f()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The same loop on the AVX2 path and the baseline path gives the same
    /// bits.
    #[test]
    fn wide_path_is_bit_identical() {
        let xs: Vec<f64> = (0..10_000).map(|i| -50.0 + 0.01 * f64::from(i)).collect();
        let run = |x: &[f64]| -> Vec<u64> {
            x.iter()
                .map(|&v| (crate::fastmath::exp(v) * crate::fastmath::ln(v.abs() + 0.5)).to_bits())
                .collect()
        };
        let a = wide(
            #[inline(always)]
            || run(&xs),
        );
        let b = run(&xs);
        assert_eq!(a, b);
    }
}
