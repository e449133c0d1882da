//! `summary.json` and `timeseries.csv` of `auger simulate`, and `auger modes --json`.

use std::path::Path;

use serde_json::{json, Value};

use crate::error::Result;
use crate::model::params::Params;
use crate::model::rod::RodMatrices;
use crate::output::atomic;
use crate::simulate::Simulation;

/// The summary with the names other tools read (see the README).
pub fn summary_json(sim: &Simulation) -> Value {
    let mut v = summary_fields(sim);
    v["step_error"] = crate::model::step_error::step_error(&sim.params);
    let limit = crate::model::limits::step_limit(&sim.params);
    if sim.params.dt_s > limit.dt_max_s * (1.0 + 1e-9) {
        // Only with --allow-coarse-dt: the run says it is not converged in the step.
        v["coarse_dt"] = json!({
            "dt_s": sim.params.dt_s,
            "step_limit_s": limit.dt_max_s,
            "reason": limit.reason,
            "note": "run with --allow-coarse-dt above the step limit: not converged in the step",
        });
    }
    v
}

fn summary_fields(sim: &Simulation) -> Value {
    let o = &sim.observables;
    let per = |f: &dyn Fn(&crate::observe::PointObservables) -> f64| -> Vec<f64> {
        o.points.iter().map(f).collect()
    };
    json!({
        "seed": sim.seed,
        "backend": sim.backend,
        "device": sim.device,
        "parameters": sim.params.to_json(),
        "measure_points_m": sim.params.measure_points_m,
        "max_radius_mm": per(&|p| p.max_radius_mm),
        "mean_radius_mm": per(&|p| p.mean_radius_mm),
        "radius_variance_mm2": per(&|p| p.radius_variance_mm2),
        "peak_axial_velocity_mm_s": per(&|p| p.peak_axial_velocity_mm_s),
        "axial_frequency_hz": per(&|p| p.axial_frequency_hz),
        "impacts": per(&|p| p.impacts),
        "contact_fraction": per(&|p| p.contact_fraction),
        "peak_normal_force_n": per(&|p| p.peak_normal_force_n),
        "max_radius_any_mm": o.max_radius_any_mm,
        "max_penetration_mm": o.max_penetration_mm,
        "bit_speed_fluctuation": o.bit_speed_fluctuation,
        "min_bit_speed_ratio": o.min_bit_speed_ratio,
        "bit_bounce_fraction": o.bit_bounce_fraction,
        "fit": sim.fit.as_ref().map(|f| json!({"a_mm": f.a_mm, "b_per_m": f.b_per_m, "r2": f.r2})),
        "wall_s": sim.wall_s,
    })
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
