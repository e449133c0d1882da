//! `summary.json` and `timeseries.csv` of `auger simulate`, and `auger modes --json`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::error::Result;
use crate::model::buckling::Buckling;
use crate::model::params::Params;
use crate::model::rod::RodMatrices;
use crate::output::atomic;
use crate::output::json::{nan_as_null, nan_as_null_scalar};
use crate::simulate::Simulation;

/// `summary.json`: the rod's observables with the names other tools read (docs/guide/cli.md),
/// what ran, and its step error. Fields in the order the file has always had them (sorted).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    #[serde(with = "nan_as_null")]
    pub axial_frequency_hz: Vec<f64>,
    pub backend: String,
    #[serde(with = "nan_as_null_scalar")]
    pub bit_bounce_fraction: f64,
    #[serde(with = "nan_as_null_scalar")]
    pub bit_speed_fluctuation: f64,
    /// The cutting law's weight on bit (the compression at the bit) against the rod's
    /// buckling loads.
    pub buckling: Buckling,
    /// Only with --allow-coarse-dt above the step limit.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub coarse_dt: Option<CoarseStep>,
    #[serde(with = "nan_as_null")]
    pub contact_fraction: Vec<f64>,
    pub device: String,
    pub fit: Option<FitSummary>,
    #[serde(with = "nan_as_null")]
    pub impacts: Vec<f64>,
    #[serde(with = "nan_as_null_scalar")]
    pub max_penetration_mm: f64,
    #[serde(with = "nan_as_null_scalar")]
    pub max_radius_any_mm: f64,
    #[serde(with = "nan_as_null")]
    pub max_radius_mm: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub mean_radius_mm: Vec<f64>,
    pub measure_points_m: Vec<f64>,
    #[serde(with = "nan_as_null_scalar")]
    pub min_bit_speed_ratio: f64,
    /// The rod's parameters, as `Params::to_json` writes them.
    pub parameters: serde_json::Value,
    #[serde(with = "nan_as_null")]
    pub peak_axial_velocity_mm_s: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub peak_normal_force_n: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub radius_variance_mm2: Vec<f64>,
    pub seed: u64,
    /// The study's step error for a run like this one, or why it does not apply.
    pub step_error: crate::model::step_error::StepError,
    pub wall_s: f64,
    /// One line per buckling load the weight on bit passes (`buckling`).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// The exponential depth–radius fit r = a·e^(b·y) of the rod's maximum radius.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FitSummary {
    pub a_mm: f64,
    pub b_per_m: f64,
    pub r2: f64,
}

/// The mark of a run above its step limit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CoarseStep {
    pub dt_s: f64,
    pub note: String,
    pub reason: String,
    pub step_limit_s: f64,
}

impl Summary {
    pub fn of(sim: &Simulation) -> Self {
        let o = &sim.observables;
        let per = |f: &dyn Fn(&crate::observe::PointObservables) -> f64| -> Vec<f64> {
            o.points.iter().map(f).collect()
        };
        let limit = crate::model::limits::step_limit(&sim.params);
        // Only with --allow-coarse-dt: the run says it is not converged in the step.
        let coarse_dt = (sim.params.dt_s > limit.dt_max_s * (1.0 + 1e-9)).then(|| CoarseStep {
            dt_s: sim.params.dt_s,
            note: "run with --allow-coarse-dt above the step limit: not converged in the step"
                .into(),
            reason: limit.reason.to_string(),
            step_limit_s: limit.dt_max_s,
        });
        let buckling = Buckling::at_weight_on_bit(&sim.params);
        Summary {
            axial_frequency_hz: per(&|p| p.axial_frequency_hz),
            backend: sim.backend.to_string(),
            bit_bounce_fraction: o.bit_bounce_fraction,
            bit_speed_fluctuation: o.bit_speed_fluctuation,
            warnings: buckling.warnings(),
            buckling,
            coarse_dt,
            contact_fraction: per(&|p| p.contact_fraction),
            device: sim.device.clone(),
            fit: sim.fit.as_ref().map(|f| FitSummary {
                a_mm: f.a_mm,
                b_per_m: f.b_per_m,
                r2: f.r2,
            }),
            impacts: per(&|p| p.impacts),
            max_penetration_mm: o.max_penetration_mm,
            max_radius_any_mm: o.max_radius_any_mm,
            max_radius_mm: per(&|p| p.max_radius_mm),
            mean_radius_mm: per(&|p| p.mean_radius_mm),
            measure_points_m: sim.params.measure_points_m.clone(),
            min_bit_speed_ratio: o.min_bit_speed_ratio,
            parameters: sim.params.to_json(),
            peak_axial_velocity_mm_s: per(&|p| p.peak_axial_velocity_mm_s),
            peak_normal_force_n: per(&|p| p.peak_normal_force_n),
            radius_variance_mm2: per(&|p| p.radius_variance_mm2),
            seed: sim.seed,
            step_error: crate::model::step_error::step_error(&sim.params),
            wall_s: sim.wall_s,
        }
    }
}

pub fn write_timeseries(path: &Path, sim: &Simulation) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["time_s".to_string()];
    for p in 1..=sim.params.measure_points_m.len() {
        header.push(format!("p{p}_x_mm"));
        header.push(format!("p{p}_z_mm"));
        header.push(format!("p{p}_radius_mm"));
        header.push(format!("p{p}_axial_velocity_mm_s"));
    }
    header.push("bit_speed_ratio".into());
    w.write_record(&header).map_err(csv_err(path))?;
    for s in &sim.samples {
        let mut row = vec![format!("{:.6}", s.time_s)];
        for p in &s.points {
            row.extend(p.iter().map(|v| format!("{:.6}", 1e3 * v)));
        }
        row.push(format!("{:.6}", s.bit_speed_ratio));
        w.write_record(&row).map_err(csv_err(path))?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| crate::Error::file(path.display(), e))?;
    atomic::write(path, &bytes)
}

fn csv_err(path: &Path) -> impl Fn(csv::Error) -> crate::Error + '_ {
    move |e| crate::Error::file(path.display(), e)
}

/// The linear model's natural frequencies.
pub struct Modes {
    pub torsional_hz: Vec<f64>,
    pub axial_hz: Vec<f64>,
    pub lateral_hz: Vec<f64>,
}

pub fn modes(p: &Params) -> Modes {
    let rod = RodMatrices::new(p);
    Modes {
        torsional_hz: rod.torsion.natural_frequencies_hz(),
        axial_hz: rod.axial.natural_frequencies_hz(),
        lateral_hz: rod.lateral.natural_frequencies_hz(),
    }
}

pub fn modes_json(p: &Params, m: &Modes, count: usize) -> Value {
    let take = |v: &[f64]| v.iter().take(count).copied().collect::<Vec<_>>();
    json!({
        "parameters": p.to_json(),
        "torsional_hz": take(&m.torsional_hz),
        "axial_hz": take(&m.axial_hz),
        "lateral_hz": take(&m.lateral_hz),
    })
}
