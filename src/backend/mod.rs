//! Backends that integrate batches of instances, and the choice between them.

pub mod cost;
pub mod cpu;
pub mod engine;
pub mod gpu;
pub mod traffic;

pub use engine::{BackendChoice, Engine};
