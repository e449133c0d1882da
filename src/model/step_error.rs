//! The step error a run carries in its outputs: the bound the convergence study measured on
//! the paper's cases (docs/step-error.json, written by benches/step-error.py from
//! `auger convergence sweeps/convergence.toml`), where a run is like the study's (implicit
//! friction, Houbolt, a step no coarser, the paper preset's rod, drive and contact stiffnesses,
//! a hardness within the study's), and a refusal to claim one otherwise.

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

/// A parameter's value, read from the rod.
type Field = fn(&Params) -> f64;

/// The fields that set the rod's discretisation, its stiffest time scales and its drive: the
/// study ran the paper preset's values, and its bounds speak only for rods that have them.
const STUDY_FIELDS: &[(&str, Field)] = &[
    ("length_m", |p| p.length_m),
    ("cells", |p| p.cells as f64),
    ("shear_modulus_pa", |p| p.shear_modulus_pa),
    ("young_modulus_pa", |p| p.young_modulus_pa),
    ("damping_s", |p| p.damping_s),
    ("flight_mass_kg_per_m", |p| p.flight_mass_kg_per_m),
    ("bit_mass_kg", |p| p.bit_mass_kg),
    ("bit_diameter_m", |p| p.bit_diameter_m),
    ("rod_diameter_m", |p| p.rod_diameter_m),
    ("drive_torsional_stiffness_n_m_per_rad", |p| {
        p.drive_torsional_stiffness_n_m_per_rad
    }),
    ("drive_axial_stiffness_n_per_m", |p| {
        p.drive_axial_stiffness_n_per_m
    }),
    ("face_lateral_stiffness_n_per_m", |p| {
        p.face_lateral_stiffness_n_per_m
    }),
    ("bit_rotational_stiffness_n_m_per_rad", |p| {
        p.bit_rotational_stiffness_n_m_per_rad
    }),
    ("geometric_stiffness", |p| {
        p.geometric_stiffness as u8 as f64
    }),
    ("bit_law", |p| p.bit_law.code() as f64),
    ("rock_profile_bins", |p| p.rock_profile_bins as f64),
    ("free span (length_m - hole_depth_m)", |p| p.free_span_m()),
    ("rotary_speed_rpm", |p| p.rotary_speed_rpm),
    ("feed_speed_m_per_min", |p| p.feed_speed_m_per_min),
    ("picks", |p| p.picks as f64),
    ("wall_stiffness_per_hardness_n_per_m", |p| {
        p.wall_stiffness_per_hardness_n_per_m
    }),
    ("wall_yield_m", |p| p.wall_yield_m),
    ("friction_regularisation_m_s", |p| {
        p.friction_regularisation_m_s
    }),
    ("stabilizer_stiffness_n_per_m", |p| {
        p.stabilizer_stiffness_n_per_m
    }),
];

/// The hardness range the study's cases span.
pub const STUDY_HARDNESS: [f64; 2] = [2.7, 4.65];

/// The study's value of `name`, where it is one of the fields the bounds need unchanged.
pub fn study_value(name: &str) -> Option<f64> {
    let paper = Params::paper();
    STUDY_FIELDS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, get)| get(&paper))
}

/// Why the study's rods are not like `p`'s: the first field that differs, or a hardness
/// outside the study's range.
fn unlike_study(p: &Params) -> Option<String> {
    let paper = Params::paper();
    for (name, get) in STUDY_FIELDS {
        let (mine, study) = (get(p), get(&paper));
        if (mine - study).abs() > 1e-9 * study.abs().max(1e-300) {
            return Some(format!(
                "{name} = {mine} is not the study's {study}: run `auger convergence` on this sweep"
            ));
        }
    }
    let [low, high] = STUDY_HARDNESS;
    if !(low..=high).contains(&p.hardness_f) {
        return Some(format!(
            "hardness_f = {} is outside the study's {low}–{high}: run `auger convergence` on this sweep",
            p.hardness_f
        ));
    }
    None
}

/// The step error of a sweep's rods when some of their parameters are drawn: `drawn` gives
/// each drawn parameter's name and the range of its draws. The bounds need every study field
/// held at the study's value and the hardness drawn within the study's range.
pub fn step_error_drawn(base: &Params, drawn: &[(&str, [f64; 2])]) -> StepError {
    for (name, [low, high]) in drawn {
        let outside = match (*name, study_value(name)) {
            ("hardness_f", _) => low < &STUDY_HARDNESS[0] || high > &STUDY_HARDNESS[1],
            (_, Some(v)) => *low != v || *high != v,
            _ => false,
        };
        if outside {
            return StepError::DoesNotApply {
                applies: false,
                reason: format!(
                    "{name} is drawn per rod over [{low}, {high}], beyond what the study ran: run `auger convergence` on this sweep"
                ),
                source: study().source,
            };
        }
    }
    step_error(base)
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
    match unlike.map(String::from).or_else(|| unlike_study(p)) {
        Some(reason) => StepError::DoesNotApply {
            applies: false,
            reason,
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
        // Another rod, another contact stiffness or a hardness the study did not run: no claim.
        for change in [
            (|p: &mut Params| p.cells = 20) as fn(&mut Params),
            |p| p.geometric_stiffness = false,
            |p| p.shear_modulus_pa = 7.96e9,
            |p| p.bit_law = crate::model::params::BitLaw::Rate,
            |p| p.hole_depth_m = Some(40.0),
            |p| p.wall_stiffness_per_hardness_n_per_m *= 2.0,
            |p| p.hardness_f = 1.5,
        ] {
            let mut p = Params::paper();
            change(&mut p);
            assert!(step_error(&p).bound("max_radius_mm").is_none(), "{p:?}");
        }
        // Within the study's hardness range and with a drawn clearance, the bounds hold.
        let mut p = Params::paper();
        p.hardness_f = 3.0;
        assert!(step_error(&p).bound("max_radius_mm").is_some());
        let drawn = [("clearance_m", [0.045, 0.055]), ("hardness_f", [2.7, 4.65])];
        assert!(step_error_drawn(&p, &drawn)
            .bound("max_radius_mm")
            .is_some());
        let wide = [("hardness_f", [2.5, 4.8])];
        assert!(step_error_drawn(&p, &wide).bound("max_radius_mm").is_none());
        let stiff = [("wall_stiffness_per_hardness_n_per_m", [2e6, 8e6])];
        assert!(step_error_drawn(&p, &stiff)
            .bound("max_radius_mm")
            .is_none());
    }
}
