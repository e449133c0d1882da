//! What a reproduction reports: every number beside the paper's (calibrated or predicted), the
//! qualitative claims, and the stages' results.

use super::calibrate::Calibration;
use super::field::FieldPrediction;
use super::{bracket, config::*};
use crate::analysis::fit::ExpFit;
use crate::analysis::stats::Summary;
use crate::drill::economy::Tradeoff;
use crate::simulate::Sample;
use serde::Serialize;

/// One comparison with the paper.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub quantity: String,
    pub paper: f64,
    pub auger: Option<f64>,
    pub relative_error: Option<f64>,
    pub role: Role,
}

/// Whether a number was fitted to the paper's value or predicted from the fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    Calibrated,
    Predicted,
}

impl std::fmt::Display for Role {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Role::Calibrated => "calibrated",
            Role::Predicted => "predicted",
        })
    }
}

/// A qualitative claim of the paper and whether the model reproduces it.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    pub claim: String,
    pub holds: bool,
    pub evidence: String,
    /// "holds", "fails" or "undecidable" where the claim was bracketed over the choices the
    /// paper does not fix (the field order, with `bracket`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<String>,
}

/// §3's deterministic case at one hardness.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub hardness_f: f64,
    pub max_radius_mm: Vec<f64>,
    pub mean_radius_mm: Vec<f64>,
    pub radius_variance_mm2: Vec<f64>,
    pub fit: Option<ExpFit>,
    pub peak_axial_velocity_mm_s: f64,
    /// The measure point (index) with the largest peak, and its dominant axial frequency.
    pub peak_point: usize,
    pub axial_frequency_hz: f64,
    #[serde(skip)]
    pub samples: Vec<Sample>,
}

/// §3's Monte Carlo distributions at one hardness.
#[derive(Clone, Debug, Serialize)]
pub struct Ensemble {
    pub hardness_f: f64,
    pub instances: usize,
    pub peak_axial_velocity_mm_s: Summary,
    pub axial_frequency_hz: Summary,
    pub max_radius_mm: Vec<Summary>,
    pub fit_b_per_m: Option<f64>,
    pub fit_b_ci95: Option<[f64; 2]>,
}

#[derive(Clone, Debug, Serialize)]
pub struct SpacingResult {
    pub hardness_f: f64,
    pub spacings_m: Vec<Option<f64>>,
    pub exceedance_probability: Vec<f64>,
    /// Wilson 95 % interval of each exceedance.
    pub exceedance_ci95: Vec<[f64; 2]>,
    pub recommended_spacing_m: Option<f64>,
    pub jump_rule_spacing_m: Option<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub config: ReproduceConfig,
    pub calibration: Calibration,
    pub rows: Vec<Row>,
    pub claims: Vec<Claim>,
    pub deterministic: Vec<Case>,
    pub monte_carlo: Vec<Ensemble>,
    pub spacing: Vec<SpacingResult>,
    pub field: Vec<FieldPrediction>,
    /// Reachable depth and stabilizers per hole by spacing, against no stabilizers.
    pub field_tradeoff: Vec<Tradeoff>,
    /// The field study over every combination of the open choices, with `bracket`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bracket: Option<bracket::Bracket>,
    pub backend: String,
    pub wall_s: f64,
}

pub(super) fn row(quantity: String, paper: f64, auger: Option<f64>, role: Role) -> Row {
    Row {
        quantity,
        paper,
        auger,
        relative_error: auger.map(|a| (a - paper) / paper),
        role,
    }
}
