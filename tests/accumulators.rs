//! The running means and variances keep their digits over a long run: a 4·10⁵-step run's radius
//! variance, mean radius and bit-speed fluctuation, accumulated on the device in f32 with Kahan
//! compensation, agree within 0.1 % with an f64 two-pass accumulation of the very samples they
//! summed (each step's f32 radius and bit speed, taken from the time series), on both backends.
//! A plain f32 running sum of the same samples is computed beside it and printed: it drifts by
//! much more, which is what the compensation is for.

mod common;

use auger::backend::Engine;
use auger::low_level::setup::Tables;
use auger::model::instance::InstanceParams;
use auger::observe::{Observables, Sample};
use auger::Params;

const STEPS: u32 = 400_000;

fn long_rod() -> Params {
    let mut p = Params::paper();
    p.length_m = 8.0;
    p.cells = 8;
    p.measure_points_m = vec![4.0];
    p.settle_s = 0.2;
    p.duration_s = STEPS as f64 * p.dt_s;
    p.validate().unwrap();
    p
}

/// (mean, variance) of `x` in f64, two passes.
fn two_pass(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    (mean, x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n)
}

/// The uncompensated f32 Welford update the step used before, on the same samples.
fn plain_f32(x: &[f64]) -> (f64, f64) {
    let (mut mean, mut m2) = (0.0f32, 0.0f32);
    for (k, &v) in x.iter().enumerate() {
        let v = v as f32;
        let delta = v - mean;
        mean += delta / (k + 1) as f32;
        m2 += delta * (v - mean);
    }
    (mean as f64, m2 as f64 / x.len() as f64)
}

fn check(backend: &str, observed: &Observables, samples: &[Sample], p: &Params) {
    let settle = p.settle_steps() as usize;
    assert_eq!(
        samples.len(),
        STEPS as usize,
        "{backend}: one sample per step"
    );
    let after = &samples[settle..];
    let radius: Vec<f64> = after.iter().map(|s| s.points[0][2]).collect();
    let speed: Vec<f64> = after.iter().map(|s| s.bit_speed_ratio).collect();
    let (r_mean, r_var) = two_pass(&radius);
    let (_, s_var) = two_pass(&speed);
    let point = &observed.points[0];
    let got_var = point.radius_variance_mm2 * 1e-6;
    let got_mean = point.mean_radius_mm * 1e-3;
    let got_speed_var = observed.bit_speed_fluctuation.powi(2);
    let (plain_mean, plain_var) = plain_f32(&radius);
    let (_, plain_speed_var) = plain_f32(&speed);
    let rel = common::rel;
    eprintln!(
        "{backend}: radius variance {got_var:.6e} vs f64 {r_var:.6e} ({:.2e}; plain f32 {:.2e}); \
         mean {:.2e} (plain {:.2e}); bit speed variance {:.2e} (plain {:.2e})",
        rel(got_var, r_var),
        rel(plain_var, r_var),
        rel(got_mean, r_mean),
        rel(plain_mean, r_mean),
        rel(got_speed_var, s_var),
        rel(plain_speed_var, s_var),
    );
    assert!(rel(got_var, r_var) < 1e-3, "{backend}: radius variance");
    assert!(rel(got_mean, r_mean) < 1e-4, "{backend}: mean radius");
    assert!(
        rel(got_speed_var, s_var) < 1e-3,
        "{backend}: bit speed variance"
    );
}

fn run(engine: &Engine, backend: &str) {
    let p = long_rod();
    let tables = Tables::<f32>::new(&p);
    let (observed, samples) = engine
        .run_sampled(&tables, InstanceParams::new(&p, 5, 0), 1)
        .unwrap();
    check(backend, &observed, &samples, &p);
}

#[test]
fn cpu_accumulators_keep_their_digits_over_400k_steps() {
    run(&Engine::cpu(1), "cpu");
}

#[test]
fn gpu_accumulators_keep_their_digits_over_400k_steps() {
    let Some(gpu) = common::gpu_or_skip("gpu_accumulators_keep_their_digits_over_400k_steps")
    else {
        return;
    };
    run(&Engine::Gpu(Box::new(gpu)), "gpu");
}
