//! The whole reproduction: calibrate, run the stages, judge the claims, and compare every number.

use super::field::FieldPrediction;
use super::{bracket, calibrate, claims::*, config::*, paper, results::*, stages::*};
use crate::backend::Engine;
use crate::error::Result;
use crate::progress::Observer;

/// Runs everything and returns the report (nothing written).
/// The whole reproduction; `observer` is told its stages in words and the rods of each, and
/// may stop it between batches.
pub fn reproduce(
    engine: &Engine,
    cfg: &ReproduceConfig,
    observer: &dyn Observer,
) -> Result<Report> {
    let start = std::time::Instant::now();
    let (calibration, group4) = calibrate::calibrate(engine, &cfg.field, cfg.duration_s, observer)?;
    let ratio = calibration.specific_energy_ratio;
    observer.say("§3 deterministic cases");
    let det = engine.run_jobs(&paper::HARDNESS, |&f| {
        deterministic(engine, f, cfg, ratio, observer)
    })?;
    observer.say("§3 Monte Carlo ensembles");
    let mc = ensembles(engine, cfg, ratio, observer)?;
    observer.say("stabilizer spacing study");
    let sp = spacing(engine, cfg, ratio, observer)?;
    observer.say("drill-ahead field groups and the spacing trade-off");
    let (field, field_tradeoff) = field_study(engine, cfg, &calibration, group4, observer)?;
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
    let mut claims = claims(&det, &mc, &sp, &field);
    let bracket = match cfg.bracket {
        false => None,
        true => {
            observer.say("the field order, bracketed over the open choices");
            let spacings: Vec<f64> = paper::FIELD_SPACINGS_M.iter().flatten().copied().collect();
            let b = bracket::bracket(
                engine,
                &cfg.field,
                ratio,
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
        rows,
        claims,
        deterministic: det,
        monte_carlo: mc,
        spacing: sp,
        field,
        field_tradeoff,
        backend: format!("{} ({})", engine.kind(), engine.device()),
        wall_s: start.elapsed().as_secs_f64(),
    })
}
