//! The whole reproduction: calibrate, run the stages, judge the claims, and compare every number.

use super::field::FieldPrediction;
use super::section3::{better_fit, fit_scale, preset_cases, section3_case};
use super::{bracket, calibrate, claims::*, config::*, paper, results::*, stages::*};
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::progress::Observer;

/// §3's cutting scale under `preset` and the configuration's bit law: the reproduction's own
/// calibration where the case is the one it calibrated (no runs), else fitted anew.
fn section3_scale(
    engine: &Engine,
    preset: &str,
    cfg: &ReproduceConfig,
    calibration: &calibrate::Calibration,
    observer: &dyn Observer,
) -> Result<(f64, f64, usize)> {
    let (f, d, r) = (
        paper::HARDNESS[0],
        cfg.duration_s,
        calibration.specific_energy_ratio,
    );
    if section3_case(preset, cfg.section3_bit_law, f, d, r)? == calibrate::paper_case(f, d, r)? {
        return Ok((r, calibration.peak_axial_velocity_mm_s, 0));
    }
    fit_scale(engine, preset, cfg.section3_bit_law, d, observer)
}

/// Runs everything and returns the report (nothing written).
/// The whole reproduction; `observer` is told its stages in words and the rods of each, and
/// may stop it between batches.
pub fn reproduce(
    engine: &Engine,
    cfg: &ReproduceConfig,
    observer: &dyn Observer,
) -> Result<Report> {
    let start = std::time::Instant::now();
    if cfg.section3_presets.is_empty() {
        return Err(Error::invalid(
            "section3_presets",
            "[]",
            "at least one preset (the ensembles' own)",
        ));
    }
    let (calibration, group4) = calibrate::calibrate(engine, &cfg.field, cfg.duration_s, observer)?;
    let law = cfg.section3_bit_law;
    observer.say(&format!(
        "§3 deterministic cases ({} law), each preset calibrated on its own",
        law.name()
    ));
    let mut runs = engine.run_jobs(&cfg.section3_presets, |preset| {
        let fit = section3_scale(engine, preset, cfg, &calibration, observer)?;
        let cases = engine.run_jobs(&paper::HARDNESS, |&f| {
            deterministic(engine, preset, f, cfg, fit.0, observer)
        })?;
        Ok((fit, cases))
    })?;
    let rod = section3_case(
        &cfg.section3_presets[0],
        law,
        paper::HARDNESS[0],
        cfg.duration_s,
        runs[0].0 .0,
    )?;
    let (depths, rod_length_m) = (rod.measure_points_m, rod.length_m);
    let presets = cfg
        .section3_presets
        .iter()
        .zip(&runs)
        .map(|(name, (fit, cases))| preset_cases(name, *fit, cases, &depths))
        .collect::<Result<Vec<_>>>()?;
    let ((fit, _, _), det) = runs.swap_remove(0);
    let section3 = Section3 {
        bit_law: law,
        better_fit: better_fit(&presets),
        presets,
    };
    observer.say("§3 Monte Carlo ensembles");
    let mc = ensembles(engine, cfg, fit, observer)?;
    observer.say("stabilizer spacing study");
    let sp = spacing(engine, cfg, fit, observer)?;
    observer.say("drill-ahead field groups and the spacing trade-off");
    let (field, field_holes, field_tradeoff) =
        field_study(engine, cfg, &calibration, group4, observer)?;
    observer.say(&format!("done in {:.0} s", start.elapsed().as_secs_f64()));
    let mut rows = vec![];
    for (k, d) in det.iter().enumerate() {
        rows.push(row(
            format!("peak axial vibration velocity, f = {} (mm/s)", d.hardness_f),
            paper::PEAK_AXIAL_VELOCITY_MM_S[k],
            Some(d.peak_axial_velocity_mm_s),
            if k == 0 {
                Role::Calibrated
            } else {
                Role::Predicted
            },
        ));
    }
    for p in &section3.presets[1..] {
        for (k, &peak) in p.peak_axial_velocity_mm_s.iter().enumerate() {
            rows.push(row(
                format!(
                    "peak axial vibration velocity, f = {}, preset {} (mm/s)",
                    paper::HARDNESS[k],
                    p.preset
                ),
                paper::PEAK_AXIAL_VELOCITY_MM_S[k],
                Some(peak),
                if k == 0 {
                    Role::Calibrated
                } else {
                    Role::Predicted
                },
            ));
        }
    }
    for (k, e) in mc.iter().enumerate() {
        rows.push(row(
            format!(
                "peak axial vibration velocity, f = {}, Monte Carlo mean (mm/s)",
                e.hardness_f
            ),
            paper::PEAK_AXIAL_VELOCITY_MM_S[k],
            Some(e.peak_axial_velocity_mm_s.mean),
            Role::Predicted,
        ));
    }
    for (k, s) in sp.iter().enumerate() {
        rows.push(row(
            format!(
                "recommended spacing, f = {}, exceedance rule (m)",
                s.hardness_f
            ),
            paper::RECOMMENDED_SPACING_M[k],
            s.recommended_spacing_m,
            Role::Predicted,
        ));
        rows.push(row(
            format!("recommended spacing, f = {}, jump rule (m)", s.hardness_f),
            paper::RECOMMENDED_SPACING_M[k],
            s.jump_rule_spacing_m,
            Role::Predicted,
        ));
    }
    let names = ["every 4 m", "every 6 m", "every 8 m", "none"];
    // A group with holes still in the seam at the last section has only a lower bound; one
    // whose every hole diverged has no number at all.
    let counted = |g: &FieldPrediction| g.diverged < g.holes;
    let depth = |g: &FieldPrediction| (g.censored == 0 && counted(g)).then_some(g.depth_m.mean);
    let increment = |g: &FieldPrediction| counted(g).then_some(g.pressure_increment_mpa.mean);
    for (k, g) in field.iter().enumerate() {
        let role = if k == 3 {
            Role::Calibrated
        } else {
            Role::Predicted
        };
        rows.push(row(
            format!("field depth, stabilizers {} (m)", names[k]),
            paper::FIELD_DEPTH_M[k],
            depth(g),
            role,
        ));
        rows.push(row(
            format!("field pressure increment, stabilizers {} (MPa)", names[k]),
            paper::FIELD_INCREMENT_MPA[k],
            increment(g),
            role,
        ));
    }
    let ratio_depth = match (depth(&field[0]), depth(&field[3])) {
        (Some(a), Some(b)) => Some(a / b),
        _ => None,
    };
    rows.push(row(
        "field depth ratio, every 4 m over none".into(),
        paper::FIELD_DEPTH_RATIO,
        ratio_depth,
        Role::Predicted,
    ));
    let reduction = match (increment(&field[0]), increment(&field[3])) {
        (Some(a), Some(b)) => Some(1.0 - a / b),
        _ => None,
    };
    rows.push(row(
        "field pressure-increment reduction, every 4 m against none".into(),
        paper::FIELD_INCREMENT_REDUCTION,
        reduction,
        Role::Predicted,
    ));
    let rule = SpacingRule {
        radius_limit_mm: cfg.radius_limit_mm,
        target_probability: cfg.target_probability,
        none_m: rod_length_m,
    };
    let mut claims = claims(&det, &mc, &sp, &rule, &field_holes, &field, &depths);
    let bracket = match cfg.bracket {
        false => None,
        true => {
            observer.say("the field order, bracketed over the open choices");
            let spacings: Vec<f64> = paper::FIELD_SPACINGS_M.iter().flatten().copied().collect();
            // The field's own calibration, not §3's.
            let b = bracket::bracket(
                engine,
                &cfg.field,
                calibration.specific_energy_ratio,
                &spacings,
                &bracket::Choice::all(),
                observer,
            )?;
            if let Some(c) = claims
                .iter_mut()
                .find(|c| c.claim.starts_with("the field depth"))
            {
                c.verdict = Some(bracket::order_verdict(&b).into());
                c.evidence.push_str(&format!(
                    "; bracketed: {}",
                    b.verdicts
                        .iter()
                        .map(|v| format!("every {} m {}", v.spacing_m, v.verdict))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            Some(b)
        }
    };
    Ok(Report {
        bracket,
        config: cfg.clone(),
        calibration,
        section3,
        rows,
        claims,
        deterministic: det,
        monte_carlo: mc,
        spacing: sp,
        field,
        field_holes,
        field_tradeoff,
        backend: format!("{} ({})", engine.kind(), engine.device()),
        wall_s: start.elapsed().as_secs_f64(),
    })
}
