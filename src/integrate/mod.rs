//! Time integration: banded factorisation, the schemes' coefficients, and small eigenproblems.

pub mod banded;
pub mod eigen;
pub mod scheme;
