//! `auger`: Monte Carlo sweeps of auger drill-rod vibration (axial, lateral, torsional, with
//! wall contact) on the CPU and, through wgpu, on the GPU.

pub mod analysis;
pub mod backend;
pub mod error;
pub mod integrate;
pub mod model;
pub mod observe;
pub mod real;
pub mod report;
pub mod rng;
pub mod simulate;

pub use error::{Error, Result};
pub use model::params::Params;
