//! Host-side analysis in f64: fits, statistics, the spacing study and sensitivity indices.

pub mod compare;
pub mod convergence;
pub mod fit;
pub mod sequential;
pub mod sobol;
pub mod spacing;
pub mod stats;
pub mod streamed;
