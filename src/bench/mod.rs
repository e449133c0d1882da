//! `auger bench`: throughput of the backends on the same instances, in the same run.

pub mod bandwidth;
pub mod peak;

use std::time::Instant;

use serde::Serialize;

use crate::backend::cost::StepCost;
use crate::backend::gpu::layout::{loop_headers_per_step, DeviceLayout};
use crate::backend::gpu::tuning::{self, GpuTuning, TuningRow, TuningSweep};
use crate::backend::traffic::StepTraffic;
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::model::params::BitLaw;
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
    /// The bit–coal law, whether the step carried the axial load's geometric stiffness, and the
    /// implicit friction.
    pub bit_law: BitLaw,
    pub geometric_stiffness: bool,
    pub implicit_friction: bool,
    /// Upload, every step and the read-back (and, on the CPU, the batches' set-up).
    pub wall_s: f64,
    pub instance_steps_per_s: f64,
    pub flops_per_instance_step: u64,
    pub gflops: f64,
    /// Per-instance state and scratch read plus written per instance-step, counted from this
    /// backend's code (backend/traffic.rs), and the rod's shared tables read.
    pub bytes_per_instance_step: f64,
    pub table_bytes_per_instance_step: f64,
    /// The invocation's private memory read plus written (the GPU's pivoted row).
    pub private_bytes_per_instance_step: f64,
    pub flops_per_byte: f64,
    /// The counted bytes moved per second at this row's rate.
    pub gb_per_s: f64,
    /// The count pass by pass.
    pub traffic: StepTraffic,
    /// GPU rows: the kernel's per-instance state buffer and the loop iterations one step makes
    /// (what llvmpipe's loop limiter counts), from the device layout.
    pub gpu_state_bytes_per_instance: Option<u64>,
    pub gpu_loop_headers_per_step: Option<u64>,
    /// GPU rows: the launch configuration measured (workgroup size, steps per dispatch).
    pub gpu_tuning: Option<GpuTuning>,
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

/// The model a benchmark steps: the paper preset's, or a variant to price a term.
#[derive(Clone, Copy, Debug)]
pub struct StepModel {
    pub bit_law: BitLaw,
    pub geometric: bool,
    pub implicit: bool,
}

impl Default for StepModel {
    /// The paper preset's.
    fn default() -> Self {
        let p = Params::paper();
        StepModel {
            bit_law: p.bit_law,
            geometric: p.geometric_stiffness,
            implicit: p.implicit_friction,
        }
    }
}

/// Runs `engine` once on `instances` instances of a `cells`-cell rod for `steps` steps, with
/// `model`'s bit law, geometric stiffness and friction.
pub fn measure(
    engine: &Engine,
    instances: u32,
    cells: u32,
    steps: u32,
    model: StepModel,
) -> Result<BenchRow> {
    if instances == 0 {
        return Err(Error::invalid("instances", 0, "must be at least 1"));
    }
    let StepModel {
        bit_law,
        geometric,
        implicit,
    } = model;
    let mut p = bench_params(cells, steps)?;
    p.bit_law = bit_law;
    p.geometric_stiffness = geometric;
    p.implicit_friction = implicit;
    let tables = Tables::<f32>::new(&p);
    let params = bench_instances(&p, instances);
    let start = Instant::now();
    let obs = engine.run(&tables, &params, &crate::progress::Stage::quiet())?;
    let wall = start.elapsed().as_secs_f64();
    std::hint::black_box(obs);
    let rate = instances as f64 * steps as f64 / wall;
    let flops = StepCost::of(&tables).total();
    let traffic = StepTraffic::of(&tables, engine.traffic_side(instances as usize));
    let bytes = traffic.bytes();
    let layout = (engine.kind() == "gpu").then(|| DeviceLayout::new(&tables));
    Ok(BenchRow {
        backend: engine.kind().to_string(),
        device: engine.device(),
        instances,
        cells,
        steps,
        bit_law,
        geometric_stiffness: geometric,
        implicit_friction: implicit,
        wall_s: wall,
        instance_steps_per_s: rate,
        flops_per_instance_step: flops,
        gflops: rate * flops as f64 / 1e9,
        bytes_per_instance_step: bytes,
        table_bytes_per_instance_step: traffic.table_bytes(),
        private_bytes_per_instance_step: traffic.private_bytes(),
        flops_per_byte: flops as f64 / bytes,
        gb_per_s: rate * bytes / 1e9,
        traffic,
        gpu_state_bytes_per_instance: layout.as_ref().map(|l| 4 * l.rows as u64),
        gpu_loop_headers_per_step: layout.as_ref().map(|l| loop_headers_per_step(&l.config)),
        gpu_tuning: engine.gpu_tuning(),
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

/// A device's roofline: its memory bandwidth and f32 peak, from its data sheet or measured.
#[derive(Clone, Debug, Serialize)]
pub struct Roofline {
    pub device: String,
    pub source: String,
    pub gb_per_s: f64,
    pub gflops: f64,
}

impl Roofline {
    /// The bound on instance-steps per second of a step that moves `bytes` and computes
    /// `flops` per instance-step: the lower of the bandwidth and the arithmetic ceilings.
    pub fn bound(&self, bytes: f64, flops: f64) -> f64 {
        (self.gb_per_s * 1e9 / bytes).min(self.gflops * 1e9 / flops)
    }
}

/// GPUs the project has no access to, by their data sheets (f32 without tensor cores): the
/// rooflines docs/PERFORMANCE.md quotes for the GPU's counted traffic.
pub fn data_sheet_gpus() -> Vec<Roofline> {
    let sheet = |device: &str, gb_per_s: f64, gflops: f64| Roofline {
        device: device.into(),
        source: "data sheet".into(),
        gb_per_s,
        gflops,
    };
    vec![
        sheet("NVIDIA H100 SXM (HBM3)", 3350.0, 67_000.0),
        sheet("NVIDIA A100 80GB SXM (HBM2e)", 2039.0, 19_500.0),
        sheet("NVIDIA GeForce RTX 4090 (GDDR6X)", 1008.0, 82_600.0),
    ]
}

/// The tuning sweep: the GPU step at every workgroup size the adapter allows times every
/// dispatch plan (adaptive, then the fixed steps per dispatch), on `instances` instances of a
/// `cells`-cell rod for `steps` steps; `tell` hears each row. The best is the fastest.
pub fn tune(
    instances: u32,
    cells: u32,
    steps: u32,
    tell: &dyn Fn(&TuningRow),
) -> Result<TuningSweep> {
    let mut rows = vec![];
    let mut device = String::new();
    let plans: Vec<Option<u32>> = std::iter::once(None)
        .chain(tuning::STEPS_PER_DISPATCH.map(Some))
        .collect();
    for workgroup_size in tuning::WORKGROUP_SIZES {
        let config = GpuTuning {
            workgroup_size,
            steps_per_dispatch: None,
        };
        // A size past this adapter's limits is left out, not an error: the sweep tries them all.
        let mut engine = match Engine::gpu_tuned(config) {
            Ok(e) => e,
            Err(Error::Invalid { .. }) => continue,
            Err(e) => return Err(e),
        };
        device = engine.device();
        for &steps_per_dispatch in &plans {
            engine.set_steps_per_dispatch(steps_per_dispatch)?;
            let row = measure(&engine, instances, cells, steps, StepModel::default())?;
            let row = TuningRow {
                workgroup_size,
                steps_per_dispatch,
                instances,
                cells,
                steps,
                instance_steps_per_s: row.instance_steps_per_s,
            };
            tell(&row);
            rows.push(row);
        }
    }
    // No best without a measurement: an adapter that launches none of the sizes is an error.
    if rows.is_empty() {
        return Err(Error::Gpu(format!(
            "the adapter launches none of the tuning sweep's workgroup sizes {:?}",
            tuning::WORKGROUP_SIZES
        )));
    }
    Ok(TuningSweep::of(device, rows))
}
