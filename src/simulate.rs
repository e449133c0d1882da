//! One deterministic instance with its time series (`auger simulate`).

use crate::analysis::fit::{exponential_fit, ExpFit};
use crate::backend::Engine;
use crate::error::Result;
use crate::model::instance::InstanceParams;
use crate::model::params::Params;
use crate::observe::Observables;
pub use crate::observe::Sample;
use crate::setup::Tables;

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
    let (observables, samples) = engine.run_sampled(&tables, instance, every)?;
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

/// The depth–radius fit of one instance's maximum radii.
pub fn fit_of(p: &Params, obs: &Observables) -> Option<ExpFit> {
    let r: Vec<f64> = obs.points.iter().map(|o| o.max_radius_mm).collect();
    exponential_fit(&p.measure_points_m, &r)
}
