//! How big the reproduction is: the paper's setup, or the tests' reduced one.

use super::field::FieldModel;
use crate::drill::HoleCourse;
use crate::model::params::BitLaw;
use serde::Serialize;

/// How big the reproduction is. `full` is the paper's setup; `quick` is the test's.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceConfig {
    /// §3's deterministic cases (and the calibration): the paper's 10 s.
    pub duration_s: f64,
    /// The bit–coal law of every §3 run (deterministic cases, ensembles, spacing study) and of
    /// their calibration: `prescribed` by default, the paper's ADAMS set-up, which applies the
    /// measured torque and feed resistance at the bit.
    pub section3_bit_law: BitLaw,
    /// The presets whose §3 deterministic cases are compared with the paper, each calibrated on
    /// its own; the first is the one the ensembles and the spacing study use.
    pub section3_presets: Vec<String>,

    pub mc_instances: u32,
    pub mc_duration_s: f64,
    pub spacing_instances: u32,
    pub spacing_duration_s: f64,
    pub spacings_m: Vec<Option<f64>>,
    pub radius_limit_mm: f64,
    pub target_probability: f64,
    pub field: FieldModel,
    /// The drill-ahead spacings of the depth-per-stabilizer trade-off (those of groups 1–3 are
    /// always drilled).
    pub tradeoff_spacings_m: Vec<f64>,
    /// Bracket the field order over the choices the paper does not fix (`bracket`): 48
    /// recalibrated drill-ahead studies, minutes of work.
    #[serde(default)]
    pub bracket: bool,
}

impl ReproduceConfig {
    pub fn full() -> Self {
        ReproduceConfig {
            duration_s: 10.0,
            section3_bit_law: BitLaw::Prescribed,
            section3_presets: vec!["paper".into(), "as-printed".into()],
            mc_instances: 32,
            mc_duration_s: 4.0,
            spacing_instances: 16,
            spacing_duration_s: 3.0,
            spacings_m: vec![Some(4.0), Some(8.0), Some(12.0), Some(16.0), None],
            radius_limit_mm: 25.0,
            target_probability: 0.1,
            field: FieldModel {
                max_sections: 40,
                holes: 16,
                duration_s: 2.0,
                settle_s: 1.0,
                steps_per_section: 6,
                seed: 4,
                course: HoleCourse::Strike,
                tilt_weight: crate::drill::steering::TiltWeight::Fixed(1.0),
                first_stabilizer_m: None,
            },
            tradeoff_spacings_m: vec![2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 12.0],
            bracket: false,
        }
    }

    /// A reduced reproduction (about half the work) for the test: shorter deterministic cases
    /// and fewer rods, but spacing cells and field runs as long as the full run's, because the
    /// spacing and field claims hinge on them.
    pub fn quick() -> Self {
        ReproduceConfig {
            duration_s: 4.0,
            mc_instances: 12,
            spacing_instances: 12,
            field: FieldModel {
                holes: 6,
                ..Self::full().field
            },
            tradeoff_spacings_m: vec![4.0, 6.0, 8.0],
            ..Self::full()
        }
    }
}
