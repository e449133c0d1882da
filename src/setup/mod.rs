//! What both backends start from, built on the host once per rod and per batch: the rod's
//! tables (operators, factors, drive schedule, measure points), the initial state and the
//! perturbation process.

pub mod initial;
pub mod perturbation;
pub mod tables;

pub use initial::InitialState;
pub use tables::Tables;
