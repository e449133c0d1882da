//! What a reproduction reports: every number beside the paper's (calibrated or predicted), the
//! qualitative claims, and the stages' results.

use super::calibrate::Calibration;
use super::field::FieldPrediction;
use super::{bracket, config::*};
use crate::analysis::compare::Difference;
use crate::analysis::fit::{ExpFit, Shape, ShapeFit};
use crate::analysis::stats::Summary;
use crate::drill::economy::Tradeoff;
use crate::model::params::BitLaw;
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

/// How a claim came out on the ensembles' intervals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Every difference the claim rests on has its 95 % interval on the claimed side of zero.
    Holds,
    /// One of them has its interval on the other side.
    Fails,
    /// Neither: some interval contains zero at the ensembles' size.
    NotResolved,
}

impl Outcome {
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Holds => "holds",
            Outcome::Fails => "fails",
            Outcome::NotResolved => "not resolved",
        }
    }
}

/// A qualitative claim of the paper and whether the model reproduces it, judged on intervals.
#[derive(Clone, Debug, Serialize)]
pub struct Claim {
    pub claim: String,
    pub outcome: Outcome,
    /// `outcome` is `holds` (kept for readers of earlier reports).
    pub holds: bool,
    /// How the intervals were found, and the rule that turns them into the outcome.
    pub method: String,
    /// Rods (or holes) per level behind each interval.
    pub n: usize,
    /// The differences' unit.
    pub unit: String,
    /// Each difference or statistic the claim rests on, oriented so that the claim says it is
    /// positive, with its 95 % interval (and p-value where a t interval gives one).
    pub differences: Vec<Difference>,
    /// The model's depth–radius shape, for the claim about it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<String>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub shape_fits: Vec<ShapeAt>,
    pub evidence: String,
    /// "holds", "fails" or "undecidable" where the claim was bracketed over the choices the
    /// paper does not fix (the field order, with `bracket`); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<String>,
}

/// The exponential and saturating laws fitted to one hardness's depth–radius curve.
#[derive(Clone, Debug, Serialize)]
pub struct ShapeAt {
    pub hardness_f: f64,
    pub fit: ShapeFit,
}

/// §3's deterministic case at one hardness.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    pub hardness_f: f64,
    pub max_radius_mm: Vec<f64>,
    pub mean_radius_mm: Vec<f64>,
    pub radius_variance_mm2: Vec<f64>,
    pub fit: Option<ExpFit>,
    /// The exponential against the saturating law on this rod's maximum radii (AICc).
    pub shape: Option<ShapeFit>,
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
    /// Every rod, in rod order: rod k of each hardness shares its random numbers.
    pub rods: Vec<RodSample>,
}

/// One Monte Carlo rod's numbers.
#[derive(Clone, Debug, Serialize)]
pub struct RodSample {
    pub peak_axial_velocity_mm_s: f64,
    pub axial_frequency_hz: f64,
    pub max_radius_mm: Vec<f64>,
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
    /// Each rod's largest radius anywhere (mm) per spacing level, in rod order: rod k of every
    /// cell shares its random numbers.
    pub max_radius_any_mm: Vec<Vec<f64>>,
}

/// One field group's holes, hole by hole (hole i is the same seam, coal and pick loads in
/// every layout).
#[derive(Clone, Debug, Serialize)]
pub struct FieldHoles {
    pub spacing_m: Option<f64>,
    /// Where each hole left the seam (m); None where its run diverged.
    pub depth_m: Vec<Option<f64>>,
    /// Holes still in the seam at the last section (their depth a lower bound).
    pub still_in_seam: Vec<bool>,
}

/// §3's deterministic cases under one preset, with its own calibration of the cutting scale.
#[derive(Clone, Debug, Serialize)]
pub struct PresetCases {
    pub preset: String,
    pub shear_modulus_pa: f64,
    /// ε/σ_c fitted so that f = 4.65 peaks at 6.474 mm/s under this preset and bit law, the peak
    /// it gives and the runs it took (0 where the reproduction's own calibration was the same).
    pub specific_energy_ratio: f64,
    pub calibrated_peak_mm_s: f64,
    pub calibration_runs: usize,
    /// At f = 4.65 / 3.7 / 2.7.
    pub peak_axial_velocity_mm_s: Vec<f64>,
    pub peak_relative_error: Vec<f64>,
    /// RMS of the relative errors of the predicted peaks (f = 3.7 and 2.7; 4.65 is calibrated).
    pub peak_rms_relative_error: f64,
    pub max_radius_mm: Vec<Vec<f64>>,
    /// Point 2 − point 1 of the maximum radius per f (mm); the paper reads 1–1.5 mm at f = 4.65
    /// and 3.7.
    pub first_jump_mm: Vec<f64>,
    /// RMS over f = 4.65 and 3.7 of the jump's distance from the paper's 1–1.5 mm (0 inside).
    pub first_jump_rms_miss_mm: f64,
    /// The depth–radius shape per f by AICc (the paper: exponential at every f).
    pub shape: Vec<Option<Shape>>,
}

/// §3 as the reproduction ran it: the bit law, and the deterministic cases under the `paper`
/// preset (steel's G, the one the ensembles use) and under `as-printed` (Table 1's G), with
/// which fits the paper better.
#[derive(Clone, Debug, Serialize)]
pub struct Section3 {
    pub bit_law: BitLaw,
    pub presets: Vec<PresetCases>,
    /// Which preset fits the paper better, by the peaks and by the radius's first jump.
    pub better_fit: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub config: ReproduceConfig,
    /// The field model's calibration (and `auger calibrate`'s); §3's own cutting scale, under
    /// its bit law, is in `section3`.
    pub calibration: Calibration,
    pub section3: Section3,
    pub rows: Vec<Row>,
    pub claims: Vec<Claim>,
    pub deterministic: Vec<Case>,
    pub monte_carlo: Vec<Ensemble>,
    pub spacing: Vec<SpacingResult>,
    pub field: Vec<FieldPrediction>,
    pub field_holes: Vec<FieldHoles>,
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
