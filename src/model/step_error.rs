//! The step error a run carries in its outputs: the bound the convergence study measured on
//! the paper's cases (docs/step-error.json, written by benches/step-error.py from
//! `auger convergence sweeps/convergence.toml`), where a run is like the study's (implicit
//! friction, Houbolt, a step no coarser), and a refusal to claim one otherwise.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::integrate::scheme::Integrator;
use crate::model::params::Params;
use crate::output::json::nan_as_null_scalar;

/// The study's bounds, as written by benches/step-error.py.
const STUDY: &str = include_str!("../../docs/step-error.json");

/// docs/step-error.json.
#[derive(Clone, Debug, Deserialize)]
struct Study {
    source: String,
    dt_s: f64,
    finest_dt_s: f64,
    observables: BTreeMap<String, Bound>,
}

/// One observable's largest change of an ensemble mean from the study's step to its finest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    #[serde(with = "nan_as_null_scalar")]
    pub absolute: f64,
    #[serde(with = "nan_as_null_scalar")]
    pub relative: f64,
}

/// `step_error` of summary.json and results.json: the study's bounds where they apply, or why
/// they do not. Fields in the order the files have always had them (sorted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum StepError {
    Applies {
        against_dt_s: f64,
        /// Always true here.
        applies: bool,
        measured_dt_s: f64,
        note: String,
        observables: BTreeMap<String, Bound>,
        source: String,
    },
    DoesNotApply {
        /// Always false here.
        applies: bool,
        reason: String,
        source: String,
    },
}

impl Default for StepError {
    /// What a results.json from before the study reads as.
    fn default() -> Self {
        StepError::DoesNotApply {
            applies: false,
            reason: "not recorded by the version that wrote this file".into(),
            source: String::new(),
        }
    }
}

impl StepError {
    /// The bound for observable `name`, where the study applies.
    pub fn bound(&self, name: &str) -> Option<&Bound> {
        match self {
            StepError::Applies { observables, .. } => observables.get(name),
            StepError::DoesNotApply { .. } => None,
        }
    }
}

fn study() -> Study {
    serde_json::from_str(STUDY).expect("docs/step-error.json holds the study's bounds")
}

/// The step error of a run of `p`: per observable the largest change of an ensemble mean from
/// the study's step to a quarter of it, relative and absolute, or why the study does not speak
/// for this run.
pub fn step_error(p: &Params) -> StepError {
    let s = study();
    let unlike = if !p.implicit_friction {
        Some("the friction is explicit (implicit_friction = false): the study measured the implicit scheme; run `auger convergence` on this sweep")
    } else if p.integrator != Integrator::Houbolt {
        Some("the integrator is not the study's (Houbolt): run `auger convergence` on this sweep")
    } else if p.dt_s > s.dt_s * (1.0 + 1e-9) {
        Some("the step is coarser than the study's: run `auger convergence` on this sweep")
    } else {
        None
    };
    match unlike {
        Some(reason) => StepError::DoesNotApply {
            applies: false,
            reason: reason.into(),
            source: s.source,
        },
        None => StepError::Applies {
            against_dt_s: s.finest_dt_s,
            applies: true,
            measured_dt_s: s.dt_s,
            note: "the largest change of an ensemble mean (32 rods per case) from dt_s to dt_s/4 over the paper's six cases: a bound for the means of rods like them, not for each rod (a rod's peak may move more)".into(),
            observables: s.observables,
            source: s.source,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::{POINT_FIELDS, ROD_FIELDS};

    #[test]
    fn every_observable_has_a_bound_and_an_explicit_run_gets_none() {
        let e = step_error(&Params::paper());
        for name in ROD_FIELDS
            .iter()
            .map(|f| f.0)
            .chain(POINT_FIELDS.iter().map(|f| f.0))
        {
            assert!(
                e.bound(name).is_some_and(|b| b.absolute.is_finite()),
                "{name}"
            );
        }
        // As JSON and back: the untagged form reads into the variant it was written from.
        let json = serde_json::to_value(&e).unwrap();
        assert_eq!(json["applies"], true);
        assert_eq!(serde_json::from_value::<StepError>(json).unwrap(), e);
        let mut p = Params::paper();
        p.implicit_friction = false;
        assert!(matches!(step_error(&p), StepError::DoesNotApply { .. }));
        p = Params::paper();
        p.dt_s *= 2.0;
        let coarse = step_error(&p);
        assert!(coarse.bound("max_radius_mm").is_none());
        assert_eq!(serde_json::to_value(&coarse).unwrap()["applies"], false);
    }
}
