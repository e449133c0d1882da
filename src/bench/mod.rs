//! `auger bench`: throughput of the backends on the same instances, in the same run.

pub mod peak;

use std::time::Instant;

use serde::Serialize;

use crate::backend::cost::StepCost;
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::setup::Tables;
use crate::Params;

/// One measured configuration.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRow {
    pub backend: String,
    pub device: String,
    pub instances: u32,
    pub cells: u32,
    pub steps: u32,
    /// Upload, every step and the read-back (and, on the CPU, the batches' set-up).
    pub wall_s: f64,
    pub instance_steps_per_s: f64,
    pub flops_per_instance_step: u64,
    pub gflops: f64,
}

/// GPU throughput over CPU throughput for one configuration.
#[derive(Clone, Debug, Serialize)]
pub struct Ratio {
    pub instances: u32,
    pub cells: u32,
    pub ratio: f64,
}

/// The rod a benchmark runs: the paper's, with `cells` cells, for `steps` steps, observing
/// from the first step so that the observables' work is included.
pub fn bench_params(cells: u32, steps: u32) -> Result<Params> {
    if steps < 2 {
        return Err(Error::invalid("steps", steps, "must be at least 2"));
    }
    let mut p = Params::paper();
    p.cells = cells;
    p.duration_s = steps as f64 * p.dt_s;
    p.settle_s = 0.0;
    p.validate()?;
    Ok(p)
}

/// Distinct seeds on one rod, as a sweep's instances are.
pub fn bench_instances(p: &Params, instances: u32) -> Vec<InstanceParams> {
    (0..instances)
        .map(|i| InstanceParams::new(p, 1, i))
        .collect()
}

/// Runs `engine` once on `instances` instances of a `cells`-cell rod for `steps` steps.
pub fn measure(engine: &Engine, instances: u32, cells: u32, steps: u32) -> Result<BenchRow> {
    if instances == 0 {
        return Err(Error::invalid("instances", 0, "must be at least 1"));
    }
    let p = bench_params(cells, steps)?;
    let tables = Tables::<f32>::new(&p);
    let params = bench_instances(&p, instances);
    let start = Instant::now();
    let obs = engine.run(&tables, &params, &|_| {})?;
    let wall = start.elapsed().as_secs_f64();
    std::hint::black_box(obs);
    let rate = instances as f64 * steps as f64 / wall;
    let flops = StepCost::of(&tables).total();
    Ok(BenchRow {
        backend: engine.kind().to_string(),
        device: engine.device(),
        instances,
        cells,
        steps,
        wall_s: wall,
        instance_steps_per_s: rate,
        flops_per_instance_step: flops,
        gflops: rate * flops as f64 / 1e9,
    })
}

/// The GPU/CPU ratio of every configuration both backends ran.
pub fn ratios(rows: &[BenchRow]) -> Vec<Ratio> {
    rows.iter()
        .filter(|g| g.backend == "gpu")
        .filter_map(|g| {
            rows.iter()
                .find(|c| c.backend == "cpu" && c.instances == g.instances && c.cells == g.cells)
                .map(|c| Ratio {
                    instances: g.instances,
                    cells: g.cells,
                    ratio: g.instance_steps_per_s / c.instance_steps_per_s,
                })
        })
        .collect()
}
