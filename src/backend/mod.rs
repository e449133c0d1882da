//! Backends that integrate batches of instances, and the choice between them.

pub mod engine;
pub mod gpu;

pub use engine::{BackendChoice, Engine};
// The CPU batch and the step's counts live under `low_level`; here by their short paths.
pub(crate) use crate::low_level::{cost, cpu, traffic};
