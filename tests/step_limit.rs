//! The step-size limit: at the largest step `model::limits` allows, every observable of the
//! paper's cases (f = 4.65, 3.7, 2.7, 10 s, with stabilizers every 4 m and without) on the model
//! the limit was measured on (the printed rod, the `rate` law, the plain beam) is within 1 % of
//! the Δt/2 run, with the friction regularisation at 0.1 m/s (see `limits::friction_step`).

mod common;

use auger::model::instance::knot_interval_s;
use auger::model::limits::{friction_step, step_limit};
use auger::observe::Observables;
use auger::Params;
use common::run_one;
use rayon::prelude::*;

/// Every observable with the scale its 1 % is taken of: its own size, except fractions and
/// ratios to Ω (scale 1: 1 % of Ω, of the time) and penetrations (the wall's yield ΔM, the
/// depth that matters to the gap element; they are a fraction of a millimetre).
fn observables(o: &Observables, p: &Params) -> Vec<(String, f64, f64)> {
    let own = |v: f64| v.abs();
    let mut v = vec![
        (
            "max_radius_any_mm".into(),
            o.max_radius_any_mm,
            own(o.max_radius_any_mm),
        ),
        (
            "max_penetration_mm".into(),
            o.max_penetration_mm,
            o.max_penetration_mm.abs().max(1e3 * p.wall_yield_m),
        ),
        ("bit_speed_fluctuation".into(), o.bit_speed_fluctuation, 1.0),
        ("min_bit_speed_ratio".into(), o.min_bit_speed_ratio, 1.0),
        ("bit_bounce_fraction".into(), o.bit_bounce_fraction, 1.0),
        (
            "mean_feed_friction_n".into(),
            o.mean_feed_friction_n,
            own(o.mean_feed_friction_n),
        ),
        (
            "mean_total_normal_force_n".into(),
            o.mean_total_normal_force_n,
            own(o.mean_total_normal_force_n),
        ),
    ];
    for (k, x) in o.points.iter().enumerate() {
        let n = |s: &str| format!("p{}_{s}", k + 1);
        v.push((n("max_radius_mm"), x.max_radius_mm, own(x.max_radius_mm)));
        v.push((n("mean_radius_mm"), x.mean_radius_mm, own(x.mean_radius_mm)));
        v.push((
            n("radius_variance_mm2"),
            x.radius_variance_mm2,
            own(x.radius_variance_mm2),
        ));
        v.push((
            n("peak_axial_velocity_mm_s"),
            x.peak_axial_velocity_mm_s,
            own(x.peak_axial_velocity_mm_s),
        ));
        v.push((
            n("axial_frequency_hz"),
            x.axial_frequency_hz,
            own(x.axial_frequency_hz),
        ));
        // Impacts: a count; its 1 % is taken of at least 100, so one impact either way passes.
        v.push((n("impacts"), x.impacts, x.impacts.abs().max(100.0)));
        v.push((n("contact_fraction"), x.contact_fraction, 1.0));
        v.push((
            n("peak_normal_force_n"),
            x.peak_normal_force_n,
            own(x.peak_normal_force_n).max(1.0),
        ));
    }
    v
}

#[test]
fn at_the_step_limit_every_observable_is_within_one_percent_of_half_the_step() {
    let mut cases = vec![];
    for f in [4.65, 3.7, 2.7] {
        for spacing in [None, Some(4.0)] {
            // The model the limit's fractions were measured on: the printed rod, the `rate`
            // law, the plain beam, the drive power's cutting scale. Under the default model the
            // step error is measured by `auger convergence` (docs/step-error.json).
            let mut p = Params::preset("as-printed").unwrap();
            p.bit_law = auger::model::params::BitLaw::Rate;
            p.geometric_stiffness = false;
            p.specific_energy_ratio = 1.195;
            // The regularisation that the friction's time scale resolves (limits::friction_step):
            // at the preset's 0.01 m/s the f = 4.65 stick–slip does not converge in Δt at all.
            p.friction_regularisation_m_s = 0.1;
            p.hardness_f = f;
            p.stabilizer_spacing_m = spacing;
            let mut limit = step_limit(&p);
            let friction = friction_step(&p).expect("wall friction");
            if friction.dt_max_s < limit.dt_max_s {
                limit = friction;
            }
            // The largest step at most the limit that keeps the perturbation's knots at the
            // same times (a whole number of steps per knot), so that Δt and Δt/2 see the same
            // forcing and differ only by resolution.
            let knot = knot_interval_s(&p);
            p.dt_s = knot / (knot / limit.dt_max_s).ceil();
            let mut half = p.clone();
            half.dt_s = p.dt_s / 2.0;
            cases.push((p, half, limit));
        }
    }
    let runs: Vec<(Observables, Observables)> = cases
        .par_iter()
        .map(|(p, half, _)| (run_one::<f32>(p, 1), run_one::<f32>(half, 1)))
        .collect();
    let mut failures = vec![];
    for ((p, _, limit), (a, b)) in cases.iter().zip(&runs) {
        let mut worst = (0.0f64, String::new());
        for ((name, x, _), (_, y, scale)) in observables(a, p).iter().zip(observables(b, p)) {
            let d = (x - y).abs() / scale.max(1e-12);
            if d > worst.0 {
                worst = (d, name.clone());
            }
            if d > 0.01 {
                failures.push(format!(
                    "f = {}, spacing {:?}, dt {:.3e}: {name} {x:.5} vs {y:.5} ({:.2} %)",
                    p.hardness_f,
                    p.stabilizer_spacing_m,
                    p.dt_s,
                    100.0 * d
                ));
            }
        }
        println!(
            "f = {}, spacing {:?}: limit {:.3e} s ({}), run at {:.3e} s; worst {} {:.3} %",
            p.hardness_f,
            p.stabilizer_spacing_m,
            limit.dt_max_s,
            limit.reason,
            p.dt_s,
            worst.1,
            100.0 * worst.0
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
