//! The float type a step runs in: f32 (the GPU's precision, the default) or f64 (the reference
//! the tests measure f32's drift against).

use num_traits::Float;

pub trait Real: Float + Copy + Send + Sync + std::fmt::Debug + Default + 'static {
    fn of(x: f64) -> Self;
    fn f64(self) -> f64;
}

impl Real for f32 {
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
    #[inline(always)]
    fn of(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn f64(self) -> f64 {
        self
    }
}
