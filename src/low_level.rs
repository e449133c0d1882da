//! The step's building blocks (the rod's tables, the integrators, the CPU batch, the SIMD
//! dispatch and blocks of lanes, the generator, the counted FLOPs and bytes, the plots, the
//! benchmarks), public for the tests, benches and tools that check them, with no promise that
//! they stay put. Inside the crate they keep their short paths (`crate::setup`,
//! `crate::backend::cpu`).

#[path = "bench/mod.rs"]
pub mod bench;
#[path = "backend/cost.rs"]
pub mod cost;
#[path = "backend/cpu/mod.rs"]
pub mod cpu;
#[path = "integrate/mod.rs"]
pub mod integrate;
#[path = "lanes.rs"]
pub mod lanes;
#[path = "report/plot.rs"]
pub mod plot;
#[path = "real.rs"]
pub mod real;
#[path = "rng.rs"]
pub mod rng;
#[path = "setup/mod.rs"]
pub mod setup;
#[path = "simd.rs"]
pub mod simd;
#[path = "backend/traffic.rs"]
pub mod traffic;
