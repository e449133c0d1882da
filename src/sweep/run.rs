//! Runs a range of a sweep's instances on a backend. Each instance depends only on (seed,
//! index), so the records do not depend on the batch size, the thread count, the shard or (within
//! f32 tolerance) the backend.

use serde::{Deserialize, Serialize};

use crate::backend::cpu::Tables;
use crate::backend::Engine;
use crate::error::Result;
use crate::model::instance::InstanceParams;
use crate::observe::Observables;
use crate::sweep::plan::SweepPlan;

/// One instance's result: what was drawn and what it reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceRecord {
    pub index: u32,
    pub group: usize,
    pub drawn: Vec<f64>,
    pub observables: Observables,
}

/// Runs instances `range` on `engine`, calling `progress` with the number finished so far.
pub fn run_range(
    plan: &SweepPlan,
    range: std::ops::Range<u32>,
    engine: &Engine,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<InstanceRecord>> {
    let tables = Tables::<f32>::new(&plan.base);
    let mut drawn = Vec::with_capacity(range.len());
    let mut params = Vec::with_capacity(range.len());
    for index in range.clone() {
        let (p, d) = plan.instance(index)?;
        params.push(InstanceParams::new(&p, plan.seed, index));
        drawn.push(d);
    }
    let observables = engine.run(&tables, &params, progress)?;
    Ok(range
        .zip(drawn)
        .zip(observables)
        .map(|((index, drawn), observables)| InstanceRecord {
            index,
            group: plan.group_of(index),
            drawn,
            observables,
        })
        .collect())
}
