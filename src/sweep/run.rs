//! Runs a range of a sweep's instances on the CPU backend: lane-major batches of consecutive
//! instances spread over a rayon pool. Each instance depends only on (seed, index), so the
//! records do not depend on the batch size, the thread count or the shard.

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::backend::cpu::{Batch, Tables};
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::observe::Observables;
use crate::sweep::plan::SweepPlan;

/// Lanes per batch: wide enough to vectorise, small enough to spread over cores.
pub const LANES: usize = 16;

/// One instance's result: what was drawn and what it reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstanceRecord {
    pub index: u32,
    pub group: usize,
    pub drawn: Vec<f64>,
    pub observables: Observables,
}

/// Runs instances `range` with `threads` worker threads (0: all cores), calling `progress` with
/// the number finished so far (from any thread).
pub fn run_range(
    plan: &SweepPlan,
    range: std::ops::Range<u32>,
    threads: usize,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<InstanceRecord>> {
    let tables = Tables::<f32>::new(&plan.base);
    let starts: Vec<u32> = range.clone().step_by(LANES).collect();
    let done = AtomicU64::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::invalid("--threads", threads, &e.to_string()))?;
    let chunks: Result<Vec<Vec<InstanceRecord>>> = pool.install(|| {
        starts
            .par_iter()
            .map(|&start| {
                let end = (start + LANES as u32).min(range.end);
                let mut drawn = vec![];
                let mut params = vec![];
                for index in start..end {
                    let (p, d) = plan.instance(index)?;
                    params.push(InstanceParams::new(&p, plan.seed, index));
                    drawn.push(d);
                }
                let mut batch = Batch::new(&tables, params);
                batch.run_with(plan.base.steps(), |_| {});
                let obs = batch.observables();
                let n =
                    done.fetch_add((end - start) as u64, Ordering::Relaxed) + (end - start) as u64;
                progress(n);
                Ok((start..end)
                    .zip(drawn)
                    .zip(obs)
                    .map(|((index, drawn), observables)| InstanceRecord {
                        index,
                        group: plan.group_of(index),
                        drawn,
                        observables,
                    })
                    .collect())
            })
            .collect()
    });
    Ok(chunks?.into_iter().flatten().collect())
}
