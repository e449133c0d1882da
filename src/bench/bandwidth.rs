//! This machine's cache bandwidth, measured as `peak.rs` measures the FMA ceiling: every core
//! streams z = x + s·y over its own three arrays, sized to stay in L1 or in L2, with the widest
//! vector loads the CPU reports (two reads and one write per element, the step's own mix of
//! about two to one). The roofline of a benchmark row is this bandwidth over its counted bytes.

use rayon::prelude::*;

/// Bytes per second streamed through one cache level by every thread at once.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Bandwidth {
    pub level: &'static str,
    /// Bytes of the three arrays per thread.
    pub bytes_per_thread: usize,
    pub gb_per_s: f64,
    pub unit: String,
    pub threads: usize,
}

/// L1 (24 KiB of arrays per thread) and L2 (768 KiB per thread), each for about `seconds`,
/// with the widest vector unit and with the baseline target the engine is built for (SSE2 on
/// x86-64: the step's own loads).
pub fn measure_cache_bandwidth(seconds: f64) -> Vec<Bandwidth> {
    let mut out = vec![];
    for (level, bytes) in [("L1", 24 << 10), ("L2", 768 << 10)] {
        let widest = widest_kernel();
        if widest.0 != "baseline" {
            out.push(measure(level, bytes, seconds, widest));
        }
        out.push(measure(level, bytes, seconds, ("baseline", triad)));
    }
    out
}

fn measure(
    level: &'static str,
    bytes: usize,
    seconds: f64,
    (unit, kernel): (&'static str, Kernel),
) -> Bandwidth {
    let threads = rayon::current_num_threads();
    let len = bytes / 3 / 4 / 64 * 64;
    let run = |passes: usize| -> f32 {
        let x = vec![1.0f32; len];
        let y = vec![0.5f32; len];
        let mut z = vec![0.0f32; len];
        for _ in 0..passes {
            kernel(&x, &y, &mut z);
        }
        std::hint::black_box(&z);
        z[len / 2]
    };
    // Calibrate on one thread, then run on all at once.
    let mut passes = 64;
    loop {
        let t = std::time::Instant::now();
        std::hint::black_box(run(passes));
        if t.elapsed().as_secs_f64() > 0.02 {
            break;
        }
        passes *= 2;
    }
    let calls = ((seconds / 0.02).ceil() as usize).max(1) * threads;
    let start = std::time::Instant::now();
    let sink: f32 = (0..calls).into_par_iter().map(|_| run(passes)).sum();
    std::hint::black_box(sink);
    let wall = start.elapsed().as_secs_f64();
    let moved = (calls * passes * len * 3 * 4) as f64;
    Bandwidth {
        level,
        bytes_per_thread: len * 3 * 4,
        gb_per_s: moved / wall / 1e9,
        unit: unit.to_string(),
        threads,
    }
}

type Kernel = fn(&[f32], &[f32], &mut [f32]);

#[cfg(target_arch = "x86_64")]
fn widest_kernel() -> (&'static str, Kernel) {
    if is_x86_feature_detected!("avx512f") {
        ("avx512f", |x, y, z| unsafe { x86::triad512(x, y, z) })
    } else if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        ("avx2+fma", |x, y, z| unsafe { x86::triad256(x, y, z) })
    } else {
        ("baseline", triad)
    }
}

#[cfg(not(target_arch = "x86_64"))]
fn widest_kernel() -> (&'static str, Kernel) {
    ("baseline", triad)
}

fn triad(x: &[f32], y: &[f32], z: &mut [f32]) {
    for ((z, &x), &y) in z.iter_mut().zip(x).zip(y) {
        *z = x + 0.5 * y;
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use std::arch::x86_64::*;

    /// # Safety
    /// The caller checked that the CPU has AVX-512F; the slices are of equal length, a multiple
    /// of 64.
    #[target_feature(enable = "avx512f")]
    pub unsafe fn triad512(x: &[f32], y: &[f32], z: &mut [f32]) {
        let s = _mm512_set1_ps(0.5);
        for i in (0..z.len()).step_by(16) {
            let v = _mm512_fmadd_ps(
                _mm512_loadu_ps(y.as_ptr().add(i)),
                s,
                _mm512_loadu_ps(x.as_ptr().add(i)),
            );
            _mm512_storeu_ps(z.as_mut_ptr().add(i), v);
        }
    }

    /// # Safety
    /// The caller checked that the CPU has AVX2 and FMA; as `triad512`.
    #[target_feature(enable = "avx2,fma")]
    pub unsafe fn triad256(x: &[f32], y: &[f32], z: &mut [f32]) {
        let s = _mm256_set1_ps(0.5);
        for i in (0..z.len()).step_by(8) {
            let v = _mm256_fmadd_ps(
                _mm256_loadu_ps(y.as_ptr().add(i)),
                s,
                _mm256_loadu_ps(x.as_ptr().add(i)),
            );
            _mm256_storeu_ps(z.as_mut_ptr().add(i), v);
        }
    }
}
