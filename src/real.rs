//! The float type a step runs in: f32 (the GPU's precision, the default) or f64 (the reference
//! the tests measure f32's drift against).

use num_traits::Float;

use crate::lanes::{Lanes, Scalars};

pub trait Real:
    Float + Lanes<Self> + Copy + Send + Sync + std::fmt::Debug + Default + 'static
{
    /// The sweeps' full block of lanes under AVX-512 (`integrate::system::WIDE_BLOCK`, 64,
    /// which `by_block` checks at compile time).
    type Wide: Lanes<Self>;
    fn of(x: f64) -> Self;
    fn f64(self) -> f64;
}

impl Real for f32 {
    #[cfg(target_arch = "x86_64")]
    type Wide = crate::lanes::F32x64;
    #[cfg(not(target_arch = "x86_64"))]
    type Wide = Scalars<f32, 64>;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn f64(self) -> f64 {
        self as f64
    }
}

impl Real for f64 {
    type Wide = Scalars<f64, 64>;
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn f64(self) -> f64 {
        self
    }
}
