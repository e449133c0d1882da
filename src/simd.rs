//! The step's hot loops compiled a second and third time for wider vector units and chosen at
//! run time, so that one binary (built for the x86-64 baseline, SSE2, to run on every node of a
//! cluster) still uses AVX2 or AVX-512 where the CPU has them. Rust never contracts a multiply
//! and an add into an FMA, so every width computes the same bits (the reference sweeps' outputs
//! are byte-identical with and without it).

use std::sync::atomic::{AtomicU8, Ordering};

/// The vector units `widest` may choose from, narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u8)]
pub enum Width {
    Baseline = 0,
    Avx2 = 1,
    Avx512 = 2,
}

impl std::str::FromStr for Width {
    type Err = String;
    /// `avx512`, `avx2` or `baseline`, as the examples that compare the widths take them.
    fn from_str(name: &str) -> Result<Self, String> {
        match name {
            "avx512" => Ok(Width::Avx512),
            "avx2" => Ok(Width::Avx2),
            "baseline" => Ok(Width::Baseline),
            other => Err(format!("width {other:?}: avx512, avx2 or baseline")),
        }
    }
}

static LIMIT: AtomicU8 = AtomicU8::new(Width::Avx512 as u8);

/// Caps the width `widest` chooses, process-wide (for tests and benchmarks that compare the
/// widths).
pub fn limit_width(w: Width) {
    LIMIT.store(w as u8, Ordering::Relaxed);
}

/// The widest unit this CPU has, within the limit.
pub fn chosen_width() -> Width {
    let limit = LIMIT.load(Ordering::Relaxed);
    #[cfg(target_arch = "x86_64")]
    {
        if limit >= Width::Avx512 as u8 && std::arch::is_x86_feature_detected!("avx512f") {
            return Width::Avx512;
        }
        if limit >= Width::Avx2 as u8 && std::arch::is_x86_feature_detected!("avx2") {
            return Width::Avx2;
        }
    }
    let _ = limit;
    Width::Baseline
}

/// Runs `f` compiled for the widest vector unit this CPU has. `f` and what it calls must be
/// inlined into it (`#[inline(always)]`) for the width to reach them.
#[inline(always)]
pub fn widest<T>(f: impl FnOnce() -> T) -> T {
    match chosen_width() {
        // SAFETY: chosen_width found AVX-512F on this CPU.
        #[cfg(target_arch = "x86_64")]
        Width::Avx512 => unsafe { avx512(f) },
        // SAFETY: chosen_width found AVX2 on this CPU.
        #[cfg(target_arch = "x86_64")]
        Width::Avx2 => unsafe { avx2(f) },
        _ => f(),
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cfg(test)]
mod tests {
    use super::Width;

    #[test]
    fn widths_parse_by_name_and_refuse_others() {
        for (name, width) in [
            ("avx512", Width::Avx512),
            ("avx2", Width::Avx2),
            ("baseline", Width::Baseline),
        ] {
            assert_eq!(name.parse::<Width>(), Ok(width));
        }
        let refused = "sse4".parse::<Width>().unwrap_err();
        assert!(refused.contains("\"sse4\""), "{refused}");
    }
}
