//! One deterministic instance with its time series (`auger simulate`).

use serde::Serialize;

use crate::analysis::fit::{exponential_fit, ExpFit};
use crate::backend::cpu::Batch;
use crate::backend::gpu::RunOptions;
use crate::backend::Engine;
use crate::error::Result;
use crate::model::instance::InstanceParams;
use crate::model::params::Params;
use crate::observe::Observables;
use crate::setup::Tables;

/// One row of `timeseries.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct Sample {
    pub time_s: f64,
    /// Per measure point: x, z (absolute, m), radius about the static position (m), axial
    /// vibration velocity (m/s).
    pub points: Vec<[f64; 4]>,
    pub bit_speed_ratio: f64,
}

pub struct Simulation {
    pub params: Params,
    /// The seed the instance's draws came from: with `params`, what reruns this exact case.
    pub seed: u64,
    /// `cpu` or `gpu`, and the device in words.
    pub backend: &'static str,
    pub device: String,
    pub observables: Observables,
    pub fit: Option<ExpFit>,
    pub samples: Vec<Sample>,
    pub wall_s: f64,
}

/// Runs one instance in f32 on `engine` and samples its state every `sample_every` steps.
pub fn simulate(p: &Params, seed: u64, sample_every: u32, engine: &Engine) -> Result<Simulation> {
    p.validate()?;
    let start = std::time::Instant::now();
    let tables = Tables::<f32>::new(p);
    let instance = InstanceParams::new(p, seed, 0);
    let every = sample_every.max(1);
    let (observables, samples) = match engine {
        Engine::Cpu { .. } => {
            let mut batch = Batch::new(&tables, vec![instance]);
            let mut samples = Vec::new();
            batch.run_with(p.steps(), |b| {
                if b.step % every == 0 {
                    samples.push(sample_of(b));
                }
            });
            (batch.observables().remove(0), samples)
        }
        Engine::Gpu(gpu) => {
            let opts = RunOptions {
                series_every: every,
                ..Default::default()
            };
            let mut run = gpu.run(&tables, &[instance], &opts, &|_| {})?;
            let samples = samples_of_series(&run.series, p, every);
            (run.observables.remove(0), samples)
        }
    };
    if let Some(at_s) = observables.diverged_at_s {
        return Err(crate::Error::Diverged {
            at_s,
            cause: crate::model::limits::likely_divergence_cause(p),
        });
    }
    let fit = fit_of(p, &observables);
    Ok(Simulation {
        params: p.clone(),
        seed,
        backend: engine.kind(),
        device: engine.device(),
        observables,
        fit,
        samples,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// The GPU's lane-0 series (4 values per point, then the bit speed ratio, per sample).
fn samples_of_series(series: &[f32], p: &Params, every: u32) -> Vec<Sample> {
    let points = p.measure_points_m.len();
    series
        .chunks_exact(4 * points + 1)
        .enumerate()
        .map(|(k, s)| Sample {
            time_s: ((k as u32 + 1) * every) as f64 * p.dt_s,
            points: (0..points)
                .map(|j| std::array::from_fn(|c| s[4 * j + c] as f64))
                .collect(),
            bit_speed_ratio: s[4 * points] as f64,
        })
        .collect()
}

/// The depth–radius fit of one instance's maximum radii.
pub fn fit_of(p: &Params, obs: &Observables) -> Option<ExpFit> {
    let r: Vec<f64> = obs.points.iter().map(|o| o.max_radius_mm).collect();
    exponential_fit(&p.measure_points_m, &r)
}

fn sample_of(b: &Batch<f32>) -> Sample {
    let t = b.tables;
    let points = t
        .measure
        .iter()
        .map(|m| {
            let w = m.weight;
            let lerp =
                |a: (f64, f64), c: (f64, f64)| (a.0 + w * (c.0 - a.0), a.1 + w * (c.1 - a.1));
            let (x, z) = lerp(
                b.lateral_position(0, m.node),
                b.lateral_position(0, m.node + 1),
            );
            let (dx, dz) = lerp(b.lateral_offset(0, m.node), b.lateral_offset(0, m.node + 1));
            let v0 = b.axial_velocity(0, m.node);
            let v1 = b.axial_velocity(0, m.node + 1);
            [x, z, (dx * dx + dz * dz).sqrt(), v0 + w * (v1 - v0)]
        })
        .collect();
    Sample {
        time_s: b.step as f64 * t.params.dt_s,
        points,
        bit_speed_ratio: b.bit_speed_ratio(0),
    }
}
