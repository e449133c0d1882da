//! `auger`: Monte Carlo sweeps of auger drill-rod vibration (axial, lateral, torsional, with
//! wall contact) on the CPU and, through wgpu, on the GPU.

// Index loops over DOFs and lanes are kept: they mirror the WGSL kernel line for line.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod backend;
pub mod bench;
pub mod drill;
pub mod error;
pub mod integrate;
pub mod memory;
pub mod model;
pub mod observe;
pub mod output;
pub mod progress;
pub mod real;
pub mod report;
pub mod reproduce;
pub mod rng;
pub mod setup;
pub mod simd;
pub mod simulate;
pub mod sweep;

pub use error::{Error, Result};
pub use model::params::Params;
