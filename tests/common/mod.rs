//! Helpers shared by the verification tests.
#![allow(dead_code)]

use auger::backend::cpu::{Batch, Tables};
use auger::model::instance::InstanceParams;
use auger::observe::Observables;
use auger::real::Real;
use auger::Params;

/// Runs one instance of `p` for its full duration in precision R.
pub fn run_one<R: Real>(p: &Params, seed: u64) -> Observables {
    p.validate().expect("valid parameters");
    let tables = Tables::<R>::new(p);
    let mut batch = Batch::new(&tables, vec![InstanceParams::new(p, seed, 0)]);
    batch.run_with(p.steps(), |_| {});
    batch.observables().remove(0)
}

/// The paper preset, shortened for CI: 3 s with 1 s settling.
pub fn short_paper(duration: f64) -> Params {
    let mut p = Params::paper();
    p.duration_s = duration;
    p
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}
