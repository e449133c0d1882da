//! One instance's row of the table, in memory.

use serde::{Deserialize, Serialize};

use crate::observe::Observables;

/// One instance's result: what was drawn and what it reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceRecord {
    pub index: u32,
    pub group: usize,
    pub drawn: Vec<f64>,
    pub observables: Observables,
}
