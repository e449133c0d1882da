//! The CPU backend: the reference step in Rust, lane-major batches, all cores.

pub mod batch;

pub use batch::{Batch, Pass};
