//! `auger reproduce`: the paper's §3 simulations and §4 field experiment, calibrated on stated
//! numbers (`calibrate.rs`) and predicted elsewhere, with every comparison's error.

pub mod bracket;
pub mod calibrate;
pub mod calibration_file;
pub(crate) mod claims;
pub(crate) mod config;
pub mod field;
pub(crate) mod page;
pub mod paper;
pub mod report;
pub(crate) mod results;
pub(crate) mod run;
pub(crate) mod section3;
pub(crate) mod stages;

pub use config::ReproduceConfig;
pub use results::{
    Case, Claim, Ensemble, FieldHoles, Outcome, PresetCases, Report, RodSample, Role, Row,
    Section3, SpacingResult,
};
pub use run::reproduce;
