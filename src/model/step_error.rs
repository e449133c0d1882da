//! The step error a run carries in its outputs: the bound the convergence study measured on
//! the paper's cases (docs/step-error.json, written by benches/step-error.py from
//! `auger convergence sweeps/convergence.toml`), where a run is like the study's (implicit
//! friction, Houbolt, a step no coarser), and a refusal to claim one otherwise.

use serde_json::{json, Value};

use crate::integrate::scheme::Integrator;
use crate::model::params::Params;

/// The study's bounds, as written by benches/step-error.py.
const STUDY: &str = include_str!("../../docs/step-error.json");

fn study() -> Value {
    serde_json::from_str(STUDY).expect("docs/step-error.json is valid JSON")
}

/// `step_error` of summary.json and results.json for a run of `p`: per observable the largest
/// change of an ensemble mean from the study's step to a quarter of it, relative and absolute
/// (`applies: true`), or why the study does not speak for this run (`applies: false`).
pub fn step_error(p: &Params) -> Value {
    let s = study();
    let dt = s["dt_s"].as_f64().expect("dt_s");
    let unlike = if !p.implicit_friction {
        Some("the friction is explicit (implicit_friction = false): the study measured the implicit scheme; run `auger convergence` on this sweep")
    } else if p.integrator != Integrator::Houbolt {
        Some("the integrator is not the study's (Houbolt): run `auger convergence` on this sweep")
    } else if p.dt_s > dt * (1.0 + 1e-9) {
        Some("the step is coarser than the study's: run `auger convergence` on this sweep")
    } else {
        None
    };
    match unlike {
        Some(reason) => json!({ "applies": false, "reason": reason, "source": s["source"] }),
        None => json!({
            "applies": true,
            "source": s["source"],
            "measured_dt_s": dt,
            "against_dt_s": s["finest_dt_s"],
            "note": "the largest change of an ensemble mean (32 rods per case) from dt_s to dt_s/4 over the paper's six cases: a bound for the means of rods like them, not for each rod (a rod's peak may move more)",
            "observables": s["observables"],
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::{POINT_FIELDS, ROD_FIELDS};

    #[test]
    fn every_observable_has_a_bound_and_an_explicit_run_gets_none() {
        let v = step_error(&Params::paper());
        assert_eq!(v["applies"], true);
        for name in ROD_FIELDS
            .iter()
            .map(|f| f.0)
            .chain(POINT_FIELDS.iter().map(|f| f.0))
        {
            assert!(v["observables"][name]["absolute"].is_number(), "{name}");
        }
        let mut p = Params::paper();
        p.implicit_friction = false;
        assert_eq!(step_error(&p)["applies"], false);
        p = Params::paper();
        p.dt_s *= 2.0;
        assert_eq!(step_error(&p)["applies"], false);
    }
}
