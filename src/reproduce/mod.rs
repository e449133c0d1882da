//! `auger reproduce`: the paper's §3 simulations and §4 field experiment, calibrated on stated
//! numbers (`calibrate.rs`) and predicted elsewhere, with every comparison's error.

pub mod bracket;
pub mod calibrate;
pub mod calibration_file;
pub mod claims;
pub mod config;
pub mod field;
pub mod page;
pub mod paper;
pub mod report;
pub mod results;
pub mod run;
pub mod stages;

pub use config::ReproduceConfig;
pub use results::{Case, Claim, Ensemble, Report, Role, Row, SpacingResult};
pub use run::reproduce;
