//! The physical model: parameters, the rod's operators, the bit–coal law, stabilizers, the
//! static equilibrium every run starts from, and the buckling loads stated beside its loads.

pub mod bha;
pub mod bit;
pub mod buckling;
pub mod hole;
pub mod instance;
pub mod limits;
pub mod params;
pub mod rock_surface;
pub mod rod;
pub mod stabilizer;
pub mod statics;
pub mod step_error;
