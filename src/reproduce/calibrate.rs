//! The calibration, stated: which parameters are fitted to which paper numbers, by routines
//! `auger calibrate` reruns. Everything else `auger reproduce` reports is a prediction.
//!
//! 1. The cutting law's scale (`specific_energy_ratio`, ε/σ_c) to the peak axial vibration
//!    velocity at f = 4.65 (6.474 mm/s) in the deterministic 10 s case: secant iterations on
//!    observer.say(peak) against observer.say(ratio), the peak being nearly proportional to the load.
//! 2. The drill-ahead field model to group 4 of Table 3 (no stabilizers) alone: the bit's
//!    lateral steerability χ so that group 4's holes leave the seam at 27 m on average (secant
//!    iterations on log depth against log χ), and the feed cylinder's area so that their mean
//!    feed-force rise reads group 4's 7 MPa increment. See `field.rs`.

use serde::{Deserialize, Serialize};

use crate::backend::Engine;
use crate::drill::{DrillGroup, HoleCourse};
use crate::error::{Error, Result};
use crate::progress::{Muted, Observer, Stage};
use crate::reproduce::field::{field_rod, FieldModel};
use crate::reproduce::paper;
use crate::Params;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Calibration {
    /// ε/σ_c of the cutting law.
    pub specific_energy_ratio: f64,
    /// The peak axial velocity at f = 4.65 with it (mm/s), and the iterations it took.
    pub peak_axial_velocity_mm_s: f64,
    pub iterations: usize,
    /// The bit's lateral steerability χ of the drill-ahead model, group 4's mean depth with it
    /// (m) and the drill-ahead runs it took.
    pub field_steerability: f64,
    pub field_group4_depth_m: f64,
    pub field_iterations: usize,
    /// The feed cylinder's effective area (m²).
    pub field_cylinder_area_m2: f64,
    /// The holes' course in the seam the field model was fitted with, and its sections'
    /// vibration runs (s): χ holds for runs of that length (None: not recorded).
    #[serde(default)]
    pub field_hole_course: HoleCourse,
    #[serde(default)]
    pub field_duration_s: Option<f64>,
    /// FNV-1a of the other fields as JSON (`calibration_file::seal`): a file edited after
    /// `calibrate` wrote it is told apart; absent in files written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fingerprint: Option<String>,
}

/// The deterministic case of §3 at hardness `f`: the paper preset in §3's 40 m hole, 10 s (or
/// `duration`), seed 1.
pub fn paper_case(f: f64, duration_s: f64, specific_energy_ratio: f64) -> Result<Params> {
    let mut p = Params::paper();
    p.hole_depth_m = Some(paper::HOLE_DEPTH_M);
    p.hardness_f = f;
    p.duration_s = duration_s;
    p.specific_energy_ratio = specific_energy_ratio;
    p.validate()?;
    Ok(p)
}

/// The largest peak axial vibration velocity over the measure points (mm/s).
pub fn peak_axial(o: &crate::observe::Observables) -> f64 {
    o.points
        .iter()
        .map(|x| x.peak_axial_velocity_mm_s)
        .fold(0.0, f64::max)
}

/// The measure point (index) with the largest peak axial vibration velocity.
pub fn peak_point(o: &crate::observe::Observables) -> usize {
    let peak = peak_axial(o);
    o.points
        .iter()
        .position(|x| x.peak_axial_velocity_mm_s == peak)
        .unwrap_or(0)
}

/// Runs instances of one rod that differ only in instance parameters (one engine call).
pub fn peak_at(engine: &Engine, f: f64, duration_s: f64, ratio: f64) -> Result<f64> {
    let p = paper_case(f, duration_s, ratio)?;
    let tables = crate::setup::Tables::<f32>::new(&p);
    let ip = crate::model::instance::InstanceParams::new(&p, 1, 0);
    let obs = engine.run(&tables, &[ip], &Stage::quiet())?;
    Ok(peak_axial(&obs[0]))
}

/// Fits `specific_energy_ratio` so that the f = 4.65 case peaks at 6.474 mm/s (to 0.5 %).
pub fn fit_cutting_scale(
    engine: &Engine,
    duration_s: f64,
    observer: &dyn Observer,
) -> Result<(f64, f64, usize)> {
    let target = paper::PEAK_AXIAL_VELOCITY_MM_S[0];
    let f = paper::HARDNESS[0];
    let mut x0 = Params::paper().specific_energy_ratio;
    let run = |x: f64, k: usize| -> Result<f64> {
        let y = peak_at(engine, f, duration_s, x)?;
        observer.say(&format!(
            "  calibration run {k}: specific_energy_ratio {x:.4} -> {y:.3} mm/s (target {target})"
        ));
        Ok(y)
    };
    let mut y0 = run(x0, 1)?;
    let mut x1 = x0 * target / y0;
    let mut y1 = run(x1, 2)?;
    for it in 2..12 {
        if (y1 / target - 1.0).abs() < 0.005 {
            return Ok((x1, y1, it));
        }
        let slope = (y1.ln() - y0.ln()) / (x1.ln() - x0.ln());
        let slope = if slope.is_finite() && slope > 0.1 {
            slope
        } else {
            1.0
        };
        let x2 = (x1.ln() + (target.ln() - y1.ln()) / slope).exp();
        (x0, y0) = (x1, y1);
        x1 = x2.clamp(0.002, 20.0);
        y1 = run(x1, it + 1)?;
    }
    if (y1 / target - 1.0).abs() < 0.02 {
        return Ok((x1, y1, 12));
    }
    Err(Error::invalid(
        "specific_energy_ratio",
        x1,
        &format!("calibration did not converge: peak {y1:.3} mm/s against {target} mm/s"),
    ))
}

/// The drill-ahead model's fit on group 4.
pub struct FieldFit {
    pub steerability: f64,
    pub group4_depth_m: f64,
    pub runs: usize,
    pub cylinder_area_m2: f64,
    /// Group 4's holes at the fitted χ.
    pub group4: DrillGroup,
}

/// Fits χ so that group 4's holes (no stabilizers) leave the seam at 27 m on average (to 1 %),
/// then the cylinder's area from their feed-force rise.
pub fn fit_field(
    engine: &Engine,
    model: &FieldModel,
    ratio: f64,
    observer: &dyn Observer,
) -> Result<FieldFit> {
    fit_field_rod(engine, model, &field_rod(ratio)?, observer)
}

/// `fit_field` for the rod `rod` (the field rod with a choice of the bracket changed).
pub fn fit_field_rod(
    engine: &Engine,
    model: &FieldModel,
    rod: &crate::Params,
    observer: &dyn Observer,
) -> Result<FieldFit> {
    let target = paper::FIELD_DEPTH_M[3];
    let run = |chi: f64, k: usize| -> Result<(f64, DrillGroup)> {
        let group = model
            .drill(engine, rod, chi, &[None], &Muted(observer))?
            .remove(0);
        let depth = group.depth().mean;
        observer.say(&format!(
            "  field calibration run {k}: steerability {chi:.5} -> group 4 depth {depth:.2} m (target {target})"
        ));
        Ok((depth, group))
    };
    // The hole's curvature is proportional to χ and its exit depth to about κ^(−1/2).
    let mut x0: f64 = 0.03;
    let (mut y0, _) = run(x0, 1)?;
    let mut x1 = x0 * (y0 / target).powi(2);
    let (mut y1, mut g1) = run(x1, 2)?;
    let mut runs = 2;
    while (y1 / target - 1.0).abs() > 0.01 && runs < 12 {
        let slope = (y1.ln() - y0.ln()) / (x1.ln() - x0.ln());
        let slope = if slope.is_finite() && slope < -0.05 {
            slope
        } else {
            -0.5
        };
        let x2 = (x1.ln() + (target.ln() - y1.ln()) / slope)
            .exp()
            .clamp(1e-5, 10.0);
        (x0, y0) = (x1, y1);
        x1 = x2;
        runs += 1;
        (y1, g1) = run(x1, runs)?;
    }
    if (y1 / target - 1.0).abs() > 0.03 {
        return Err(Error::invalid(
            "field_steerability",
            x1,
            &format!("calibration did not converge: group 4 depth {y1:.2} m against {target} m"),
        ));
    }
    let rise = g1.feed_rise().mean;
    if !(rise.is_finite() && rise > 0.0) {
        return Err(Error::invalid(
            "field_cylinder_area_m2",
            rise,
            "group 4's feed force does not rise from the first section to the stop",
        ));
    }
    Ok(FieldFit {
        steerability: x1,
        group4_depth_m: y1,
        runs,
        cylinder_area_m2: rise / (paper::FIELD_INCREMENT_MPA[3] * 1e6),
        group4: g1,
    })
}

/// Runs both calibrations; also returns group 4's holes at the calibrated χ.
pub fn calibrate(
    engine: &Engine,
    model: &FieldModel,
    duration_s: f64,
    observer: &dyn Observer,
) -> Result<(Calibration, DrillGroup)> {
    observer.say("calibrating the cutting law on the f = 4.65 peak axial velocity");
    let (ratio, peak, iterations) = fit_cutting_scale(engine, duration_s, observer)?;
    observer.say(&format!(
        "specific_energy_ratio = {ratio:.4} ({peak:.3} mm/s after {iterations} runs); drill-ahead calibration on group 4"
    ));
    let fit = fit_field(engine, model, ratio, observer)?;
    let calibration = Calibration {
        specific_energy_ratio: ratio,
        peak_axial_velocity_mm_s: peak,
        iterations,
        field_steerability: fit.steerability,
        field_group4_depth_m: fit.group4_depth_m,
        field_iterations: fit.runs,
        field_cylinder_area_m2: fit.cylinder_area_m2,
        field_hole_course: model.course,
        field_duration_s: Some(model.duration_s),
        fingerprint: None,
    };
    Ok((super::calibration_file::seal(calibration), fit.group4))
}
