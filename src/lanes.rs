//! The blocks of lanes the sweeps compute on: a value per lane with elementwise arithmetic, as
//! a plain array (`Scalars`, which the compiler vectorises at whatever width it targets) or,
//! under AVX-512, as four 16-lane registers (`F32x64`). The windows of a sweep are then values
//! the compiler keeps in registers: an array of 64 lanes indexed in a loop stayed on the stack,
//! and each multiply-add of a dependent chain waited on a store and a reload (docs/PERFORMANCE.md,
//! "The sweeps' windows in registers"). Every operation is one IEEE operation per lane, never
//! fused, so both kinds give the same bits.

use std::ops::{Add, Div, Mul, Sub};

/// A block of `WIDTH` lanes of `R`.
pub trait Lanes<R>:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    const WIDTH: usize;
    /// Every lane `x`.
    fn splat(x: R) -> Self;
    /// The first `WIDTH` values of `from`.
    fn load(from: &[R]) -> Self;
    /// Into the first `WIDTH` values of `to`.
    fn store(self, to: &mut [R]);
}

/// One lane, so that the formulas written over `Lanes` serve a scalar too.
macro_rules! one_lane {
    ($($t:ty),*) => {$(
        impl Lanes<$t> for $t {
            const WIDTH: usize = 1;
            #[inline(always)]
            fn splat(x: $t) -> Self {
                x
            }
            #[inline(always)]
            fn load(from: &[$t]) -> Self {
                from[0]
            }
            #[inline(always)]
            fn store(self, to: &mut [$t]) {
                to[0] = self;
            }
        }
    )*};
}
one_lane!(f32, f64);

/// `W` lanes as an array, each operation a loop the compiler vectorises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scalars<R, const W: usize>(pub [R; W]);

macro_rules! elementwise {
    ($op:ident, $f:ident) => {
        impl<R: $op<Output = R> + Copy, const W: usize> $op for Scalars<R, W> {
            type Output = Self;
            #[inline(always)]
            fn $f(mut self, o: Self) -> Self {
                for l in 0..W {
                    self.0[l] = self.0[l].$f(o.0[l]);
                }
                self
            }
        }
    };
}
elementwise!(Add, add);
elementwise!(Sub, sub);
elementwise!(Mul, mul);
elementwise!(Div, div);

impl<R, const W: usize> Lanes<R> for Scalars<R, W>
where
    R: Copy + Add<Output = R> + Sub<Output = R> + Mul<Output = R> + Div<Output = R>,
{
    const WIDTH: usize = W;
    #[inline(always)]
    fn splat(x: R) -> Self {
        Scalars([x; W])
    }
    #[inline(always)]
    fn load(from: &[R]) -> Self {
        Scalars(from[..W].try_into().expect("a block of W lanes"))
    }
    #[inline(always)]
    fn store(self, to: &mut [R]) {
        to[..W].copy_from_slice(&self.0);
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx512::F32x64;

#[cfg(target_arch = "x86_64")]
mod avx512 {
    use super::Lanes;
    use std::arch::x86_64::{
        __m512, _mm512_add_ps, _mm512_div_ps, _mm512_loadu_ps, _mm512_mul_ps, _mm512_set1_ps,
        _mm512_storeu_ps, _mm512_sub_ps,
    };
    use std::ops::{Add, Div, Mul, Sub};

    /// 64 f32 lanes in four AVX-512 registers: four independent vectors in flight at each
    /// operation of a dependent chain.
    ///
    /// Its operations run AVX-512F instructions: it is used only inside code compiled for
    /// AVX-512 (`simd::widest`) and only where `simd::chosen_width` found the unit on this CPU
    /// (`integrate::system::sweep_block_lanes`).
    #[derive(Clone, Copy, Debug)]
    pub struct F32x64([__m512; 4]);

    macro_rules! elementwise {
        ($op:ident, $f:ident, $intrinsic:ident) => {
            impl $op for F32x64 {
                type Output = Self;
                #[inline(always)]
                fn $f(self, o: Self) -> Self {
                    let (a, b) = (self.0, o.0);
                    // SAFETY: an F32x64 exists only where the CPU has AVX-512F (see the type).
                    unsafe {
                        F32x64([
                            $intrinsic(a[0], b[0]),
                            $intrinsic(a[1], b[1]),
                            $intrinsic(a[2], b[2]),
                            $intrinsic(a[3], b[3]),
                        ])
                    }
                }
            }
        };
    }
    elementwise!(Add, add, _mm512_add_ps);
    elementwise!(Sub, sub, _mm512_sub_ps);
    elementwise!(Mul, mul, _mm512_mul_ps);
    elementwise!(Div, div, _mm512_div_ps);

    impl Lanes<f32> for F32x64 {
        const WIDTH: usize = 64;
        #[inline(always)]
        fn splat(x: f32) -> Self {
            // SAFETY: an F32x64 exists only where the CPU has AVX-512F (see the type).
            let v = unsafe { _mm512_set1_ps(x) };
            F32x64([v; 4])
        }
        #[inline(always)]
        fn load(from: &[f32]) -> Self {
            let from = &from[..64];
            // SAFETY: 64 values in bounds (sliced above); the CPU has AVX-512F (see the type).
            unsafe {
                F32x64([
                    _mm512_loadu_ps(from.as_ptr()),
                    _mm512_loadu_ps(from.as_ptr().add(16)),
                    _mm512_loadu_ps(from.as_ptr().add(32)),
                    _mm512_loadu_ps(from.as_ptr().add(48)),
                ])
            }
        }
        #[inline(always)]
        fn store(self, to: &mut [f32]) {
            let to = &mut to[..64];
            // SAFETY: 64 values in bounds (sliced above); the CPU has AVX-512F (see the type).
            unsafe {
                _mm512_storeu_ps(to.as_mut_ptr(), self.0[0]);
                _mm512_storeu_ps(to.as_mut_ptr().add(16), self.0[1]);
                _mm512_storeu_ps(to.as_mut_ptr().add(32), self.0[2]);
                _mm512_storeu_ps(to.as_mut_ptr().add(48), self.0[3]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Lanes, Scalars};

    /// Values every operation must treat as f32 does: signed zeros, subnormals, infinities,
    /// NaN, and a spread of ordinary magnitudes.
    fn awkward(seed: u32) -> Vec<f32> {
        let special = [
            0.0,
            -0.0,
            f32::MIN_POSITIVE / 4.0,
            -f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            1.0,
            3.0,
            f32::MAX,
        ];
        let mut x = seed;
        (0..64)
            .map(|k| {
                x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                if k % 5 == 0 {
                    special[(x >> 8) as usize % special.len()]
                } else {
                    f32::from_bits(0x3000_0000 + (x >> 6)) * if x & 1 == 0 { 1.0 } else { -1.0 }
                }
            })
            .collect()
    }

    /// Every operation of `F32x64` gives `Scalars`' bits (which are f32's, lane by lane).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_registers_give_the_bits_of_f32() {
        use super::F32x64;
        if !std::arch::is_x86_feature_detected!("avx512f") {
            eprintln!("avx512_registers_give_the_bits_of_f32: skipped, this CPU has no AVX-512F");
            return;
        }
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for seed in 0..20 {
            let (a, b) = (awkward(seed), awkward(seed + 100));
            let (sa, sb) = (Scalars::<f32, 64>::load(&a), Scalars::<f32, 64>::load(&b));
            let (va, vb) = (F32x64::load(&a), F32x64::load(&b));
            let ops: [(&str, Scalars<f32, 64>, F32x64); 5] = [
                ("add", sa + sb, va + vb),
                ("sub", sa - sb, va - vb),
                ("mul", sa * sb, va * vb),
                ("div", sa / sb, va / vb),
                ("splat", Scalars::splat(a[7]), F32x64::splat(a[7])),
            ];
            for (name, scalar, wide) in ops {
                let mut got = vec![0.0f32; 64];
                wide.store(&mut got);
                assert_eq!(bits(&got), bits(&scalar.0), "{name}, seed {seed}");
            }
        }
    }
}
