//! This machine's f32 fused-multiply-add ceiling, measured: independent FMA chains on the widest
//! vector unit the CPU reports (AVX-512, else AVX2+FMA), on every core. The "% of peak" of a
//! benchmark row is against this number.

use rayon::prelude::*;

/// The measured ceiling and the vector unit it used.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CpuPeak {
    pub gflops: f64,
    pub unit: String,
    pub threads: usize,
}

/// A probe kernel: `iters` rounds of independent FMAs, returning a value to keep them alive.
type Kernel = fn(u64) -> f32;

/// Runs for about `seconds` on every rayon thread; None where no FMA unit is detected.
pub fn measure_cpu_peak(seconds: f64) -> Option<CpuPeak> {
    let threads = rayon::current_num_threads();
    let (unit, kernel) = detect()?;
    // Calibrate the iteration count on one thread, then run it on all of them at once.
    let mut iters = 1u64 << 16;
    loop {
        let t = std::time::Instant::now();
        std::hint::black_box(kernel(iters));
        if t.elapsed().as_secs_f64() > 0.05 {
            break;
        }
        iters *= 2;
    }
    let per_call = flops_per_iter(unit) * iters as f64;
    let calls = ((seconds / 0.05).ceil() as usize).max(1) * threads;
    let start = std::time::Instant::now();
    let sink: f32 = (0..calls).into_par_iter().map(|_| kernel(iters)).sum();
    std::hint::black_box(sink);
    let wall = start.elapsed().as_secs_f64();
    Some(CpuPeak {
        gflops: per_call * calls as f64 / wall / 1e9,
        unit: unit.to_string(),
        threads,
    })
}

/// Eight independent accumulators of 16 (AVX-512) or 8 (AVX2) lanes, 2 flops per lane per FMA.
fn flops_per_iter(unit: &str) -> f64 {
    let lanes = if unit == "avx512f" { 16.0 } else { 8.0 };
    8.0 * lanes * 2.0
}

#[cfg(target_arch = "x86_64")]
fn detect() -> Option<(&'static str, Kernel)> {
    if is_x86_feature_detected!("avx512f") {
        Some(("avx512f", |n| unsafe { x86::fma512(n) }))
    } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        Some(("avx2+fma", |n| unsafe { x86::fma256(n) }))
    } else {
        None
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn detect() -> Option<(&'static str, Kernel)> {
    None
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// # Safety
    /// The caller checked that the CPU has AVX-512F.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn fma512(iters: u64) -> f32 {
        let m = _mm512_set1_ps(0.999_999);
        let a = _mm512_set1_ps(1e-7);
        let mut acc = [_mm512_set1_ps(1.0); 8];
        for _ in 0..iters {
            for v in acc.iter_mut() {
                *v = _mm512_fmadd_ps(*v, m, a);
            }
        }
        let mut s = _mm512_setzero_ps();
        for v in acc {
            s = _mm512_add_ps(s, v);
        }
        _mm512_reduce_add_ps(s)
    }

    /// # Safety
    /// The caller checked that the CPU has AVX2 and FMA.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn fma256(iters: u64) -> f32 {
        let m = _mm256_set1_ps(0.999_999);
        let a = _mm256_set1_ps(1e-7);
        let mut acc = [_mm256_set1_ps(1.0); 8];
        for _ in 0..iters {
            for v in acc.iter_mut() {
                *v = _mm256_fmadd_ps(*v, m, a);
            }
        }
        let mut s = _mm256_setzero_ps();
        for v in acc {
            s = _mm256_add_ps(s, v);
        }
        let mut out = [0.0f32; 8];
        _mm256_storeu_ps(out.as_mut_ptr(), s);
        out.iter().sum()
    }
}
