//! The physical model: parameters, the rod's operators, the bit–coal law, stabilizers, and the
//! static equilibrium every run starts from.

pub mod bha;
pub mod bit;
pub mod hole;
pub mod instance;
pub mod limits;
pub mod params;
pub mod rock_surface;
pub mod rod;
pub mod stabilizer;
pub mod statics;
pub mod step_error;
