//! The CPU backend: the reference step in Rust, lane-major batches, all cores.

pub mod batch;
pub mod system;
pub mod tables;

pub use batch::Batch;
pub use tables::Tables;
