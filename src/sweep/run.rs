//! Runs a range of a sweep's instances on a backend. Each instance depends only on (seed,
//! index), so the records do not depend on the batch size, the thread count, the shard or (within
//! f32 tolerance) the backend.

use crate::backend::Engine;
use crate::progress::Stage;
use crate::setup::Tables;
use std::collections::BTreeMap;

use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::model::limits;
use crate::sweep::plan::SweepPlan;
use crate::sweep::table::InstanceRecord;

/// A range of a sweep's instances, each drawn once and checked, ready to run.
pub struct Prepared {
    /// The instances' indices, in the order of `params`.
    pub indices: Vec<u32>,
    pub params: Vec<InstanceParams>,
    pub drawn: Vec<Vec<f64>>,
    /// The checks' warnings, one line per field with its count and first instance.
    pub warnings: Vec<String>,
}

/// Draws every instance of `range` and checks it before anything runs (`limits::check`: the
/// model's validity and the step limit are errors naming the instance; implausible values are
/// counted per field).
pub fn prepare(plan: &SweepPlan, range: std::ops::Range<u32>) -> Result<Prepared> {
    prepare_indices(plan, range.collect())
}

/// `prepare` for any list of instances (a stopping round adds rods to every grid point).
pub fn prepare_indices(plan: &SweepPlan, indices: Vec<u32>) -> Result<Prepared> {
    let mut checks = Checks::default();
    let mut drawn = Vec::with_capacity(indices.len());
    let mut params = Vec::with_capacity(indices.len());
    let each = draw_in_parallel(plan, &indices, |index, p, d| {
        let (seed, key) = plan.noise_key(index);
        (InstanceParams::new(p, seed, key), d)
    })?;
    for (&index, ((p, d), warnings)) in indices.iter().zip(each) {
        checks.count(index, warnings);
        params.push(p);
        drawn.push(d);
    }
    let warnings = checks.warnings();
    Ok(Prepared {
        indices,
        params,
        drawn,
        warnings,
    })
}

/// Draws and checks every instance of `range` without keeping them (a streamed sweep checks
/// all before it runs any, then draws each chunk again): the checks' warnings.
pub fn check_range(plan: &SweepPlan, range: std::ops::Range<u32>) -> Result<Vec<String>> {
    const BLOCK: u32 = 16_384;
    let mut checks = Checks::default();
    let mut first = range.start;
    while first < range.end {
        let end = (first as u64 + BLOCK as u64).min(range.end as u64) as u32;
        let indices: Vec<u32> = (first..end).collect();
        let each = draw_in_parallel(plan, &indices, |_, _, _| ())?;
        for (&index, (_, warnings)) in indices.iter().zip(each) {
            checks.count(index, warnings);
        }
        first = end;
    }
    Ok(checks.warnings())
}

/// A check's warnings for one instance: (field, text).
type Warnings = Vec<(&'static str, String)>;

/// Draws and checks `indices` on all cores, one grid point's run of them at a time (a Latin
/// hypercube keeps one grid point's permutations), keeping `keep` of each draw, in order. The
/// first error in index order is returned.
fn draw_in_parallel<T: Send>(
    plan: &SweepPlan,
    indices: &[u32],
    keep: impl Fn(u32, &crate::model::params::Params, Vec<f64>) -> T + Sync,
) -> Result<Vec<(T, Warnings)>> {
    use rayon::prelude::*;
    let allow_coarse = plan.file.sweep.allow_coarse_dt;
    let step_chosen = plan.file.overrides.contains_key("dt_s");
    let mut out = Vec::with_capacity(indices.len());
    for run in indices.chunk_by(|a, b| plan.group_of(*a) == plan.group_of(*b)) {
        let drawn: Vec<Result<(T, Warnings)>> = run
            .par_iter()
            .map(|&index| {
                let (p, d) = plan.instance(index)?;
                let warnings = limits::check(&p, allow_coarse, step_chosen).map_err(|e| {
                    Error::invalid(
                        "instance",
                        format!("{index} ({})", plan.describe(index, &d)),
                        &e.to_string(),
                    )
                })?;
                Ok((keep(index, &p, d), warnings))
            })
            .collect();
        for d in drawn {
            out.push(d?);
        }
    }
    Ok(out)
}

/// The warnings of `limits::check` over many instances, counted per field with the first
/// instance.
#[derive(Default)]
struct Checks {
    warned: BTreeMap<&'static str, (u64, u32, String)>,
    seen: u64,
}

impl Checks {
    fn count(&mut self, index: u32, warnings: Warnings) {
        for (field, text) in warnings {
            self.warned.entry(field).or_insert((0, index, text)).0 += 1;
        }
        self.seen += 1;
    }

    fn warnings(self) -> Vec<String> {
        let n = self.seen;
        self.warned
            .into_values()
            .map(|(count, first, text)| {
                format!("{count} of {n} instances: {text} (first: instance {first})")
            })
            .collect()
    }
}

/// Runs prepared instances on `engine`, calling `progress` with the number finished so far.
pub fn run_prepared(
    plan: &SweepPlan,
    prepared: Prepared,
    engine: &Engine,
    progress: &Stage,
) -> Result<Vec<InstanceRecord>> {
    let tables = Tables::<f32>::new(&plan.base);
    let observables = engine.run(&tables, &prepared.params, progress)?;
    Ok(prepared
        .indices
        .into_iter()
        .zip(prepared.drawn)
        .zip(observables)
        .map(|((index, drawn), observables)| InstanceRecord {
            index,
            group: plan.group_of(index),
            drawn,
            observables,
        })
        .collect())
}

/// `prepare` then `run_prepared`: instances `range` checked and run on `engine`.
pub fn run_range(
    plan: &SweepPlan,
    range: std::ops::Range<u32>,
    engine: &Engine,
    progress: &Stage,
) -> Result<Vec<InstanceRecord>> {
    run_prepared(plan, prepare(plan, range)?, engine, progress)
}
