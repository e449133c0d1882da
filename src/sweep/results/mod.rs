//! What a sweep's rows say: the ensemble statistics of `results.json`, the Sobol' indices of a
//! `[sensitivity]` design, and the account of diverged rods a run is refused or flagged by.

pub(crate) mod diverged;
pub mod ensemble;
pub mod sensitivity;
