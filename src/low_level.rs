//! The step's building blocks (the rod's tables, the integrators, the SIMD dispatch, the
//! generator, the benchmarks), public for the tests, benches and tools that check them, with no
//! promise that they stay put. Inside the crate they keep their short paths (`crate::setup`).

#[path = "bench/mod.rs"]
pub mod bench;
#[path = "integrate/mod.rs"]
pub mod integrate;
#[path = "real.rs"]
pub mod real;
#[path = "rng.rs"]
pub mod rng;
#[path = "setup/mod.rs"]
pub mod setup;
#[path = "simd.rs"]
pub mod simd;
