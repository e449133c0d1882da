//! Studies run end to end with their rules: what the CLI's commands call, and what a host
//! program calls in their place.

pub mod sweep;
