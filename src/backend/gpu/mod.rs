//! The GPU backend: the step as WGSL compute shaders through wgpu, one invocation per instance.

pub mod context;
pub mod layout;
pub mod rng_check;
pub mod shaders;
pub mod stepper;
pub mod tuning;

pub use context::{list_adapters, AdapterSummary, GpuContext};
pub use stepper::{GpuRun, GpuStepper, RunOptions};
