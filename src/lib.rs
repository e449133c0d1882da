//! `auger`: Monte Carlo sweeps of auger drill-rod vibration (axial, lateral, torsional, with
//! wall contact) on the CPU and, through wgpu, on the GPU.

// Index loops over DOFs and lanes are kept: they mirror the WGSL kernel line for line.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod backend;
pub mod drill;
pub mod error;
mod memory;
pub mod model;
pub mod observe;
pub mod output;
pub mod progress;
pub mod report;
pub mod reproduce;
pub mod simulate;
pub mod studies;
pub mod sweep;

pub mod low_level;
pub(crate) use low_level::{integrate, lanes, real, rng, setup, simd};

// The front door: what a program that runs sweeps needs, by name. Everything else is reachable
// through its module for tests, benches and tools, with no promise that it stays put.
pub use backend::{BackendChoice, Engine};
pub use error::{Error, Result};
pub use model::params::Params;
pub use observe::{Observables, PointObservables};
pub use progress::{Cancel, Observer, Quiet, Tick};
pub use report::results::Complete;
pub use simulate::{simulate, Simulation};
pub use studies::sweep::{merge, Outcome, RunOptions, Stopped, Sweep};
pub use sweep::results::ensemble::{GroupResult, PerPoint, SweepResults};
pub use sweep::stopping::StoppingReport;
pub use sweep::table::InstanceRecord;
pub use sweep::Shard;

// A run's engine is shared by its worker threads and may be handed to another thread.
const _: () = {
    const fn send_and_sync<T: Send + Sync>() {}
    send_and_sync::<Engine>();
    send_and_sync::<Sweep>();
};
