//! Backends that integrate batches of instances.

pub mod cpu;
