//! Time integration: banded factorisation, each system's effective matrix, the schemes'
//! coefficients, one implicit step of a system, and small eigenproblems.

pub mod banded;
pub mod effective;
pub mod eigen;
pub mod scheme;
pub mod system;
