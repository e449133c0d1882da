//! What a sweep's rows say: the ensemble statistics of `results.json`, the Sobol' indices of a
//! `[sensitivity]` design, the account of diverged rods a run is refused or flagged by, and
//! each grid point's weight on bit against its rods' buckling loads.

pub mod buckling;
pub(crate) mod diverged;
pub mod ensemble;
pub mod sensitivity;
