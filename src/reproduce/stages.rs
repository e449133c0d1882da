//! The stages: §3's deterministic cases and Monte Carlo ensembles, the spacing study and §4's
//! field groups, each refused whole if one of its rods diverged.

use super::calibrate::{paper_case, peak_axial, peak_point, Calibration};
use super::field::FieldPrediction;
use super::{config::*, field, paper, results::*};
use crate::analysis::stats::summarise;
use crate::backend::Engine;
use crate::drill::economy::{tradeoff, Tradeoff};
use crate::drill::DrillGroup;
use crate::error::Result;
use crate::progress::{Observer, Stage};
use crate::simulate::simulate;
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::ensemble::analyse;
use crate::sweep::run::run_range;
use crate::sweep::schema::{Design, Distribution, SpacingStudy, SweepFile, SweepSection};
use crate::sweep::table::InstanceRecord;

pub(super) fn deterministic(
    engine: &Engine,
    f: f64,
    cfg: &ReproduceConfig,
    ratio: f64,
    observer: &dyn Observer,
) -> Result<Case> {
    let p = paper_case(f, cfg.duration_s, ratio)?;
    let sim = simulate(&p, 1, 25, engine)?;
    observer.say(&format!("  f = {f}: {:.1} s wall", sim.wall_s));
    let o = &sim.observables;
    let peak = peak_axial(o);
    let peak_point = peak_point(o);
    Ok(Case {
        hardness_f: f,
        max_radius_mm: o.points.iter().map(|x| x.max_radius_mm).collect(),
        mean_radius_mm: o.points.iter().map(|x| x.mean_radius_mm).collect(),
        radius_variance_mm2: o.points.iter().map(|x| x.radius_variance_mm2).collect(),
        fit: sim.fit.clone(),
        peak_axial_velocity_mm_s: peak,
        peak_point,
        axial_frequency_hz: o.points[peak_point].axial_frequency_hz,
        samples: sim.samples,
    })
}

/// The sweep of a §3 stage: the paper's rod in §3's 40 m hole at the calibrated cutting scale,
/// clearance and pick-load noise drawn by Latin hypercube, over the three hardnesses and
/// `spacings`.
pub(super) fn paper_sweep(
    instances: u32,
    seed: u64,
    duration: f64,
    ratio: f64,
    spacings: &[Option<f64>],
    cfg: &ReproduceConfig,
) -> SweepFile {
    use toml::Value::{Float, String as Text};
    SweepFile {
        sweep: SweepSection {
            preset: "paper".into(),
            instances: instances as i64,
            seed,
            design: Design::LatinHypercube,
            allow_diverged: false,
            allow_coarse_dt: false,
        },
        overrides: [
            ("duration_s".to_string(), Float(duration)),
            ("specific_energy_ratio".to_string(), Float(ratio)),
            ("hole_depth_m".to_string(), Float(paper::HOLE_DEPTH_M)),
        ]
        .into(),
        random: [
            (
                "clearance_m".to_string(),
                Distribution::Uniform {
                    low: 0.048,
                    high: 0.052,
                },
            ),
            (
                "perturbation_std".to_string(),
                Distribution::TruncatedNormal {
                    mean: 0.15,
                    std: 0.03,
                    low: 0.05,
                    high: 0.3,
                },
            ),
        ]
        .into(),
        grid: [
            (
                "hardness_f".to_string(),
                vec![Float(4.65), Float(3.7), Float(2.7)],
            ),
            (
                "stabilizer_spacing_m".to_string(),
                spacings
                    .iter()
                    .map(|s| s.map_or(Text("none".into()), Float))
                    .collect(),
            ),
        ]
        .into(),
        spacing_study: Some(SpacingStudy {
            radius_limit_mm: cfg.radius_limit_mm,
            target_probability: cfg.target_probability,
            jump_mm: 1.0,
        }),
        sensitivity: None,
        stopping: None,
        optimize: None,
    }
}

/// Refuses a study of `what` with a diverged rod, as `sweep` refuses one without
/// `allow_diverged`: a report whose ensembles or exceedances include rods that left their
/// physical bounds would pass them off as results.
pub(super) fn refuse_diverged(
    plan: &SweepPlan,
    records: &[InstanceRecord],
    what: &str,
) -> Result<()> {
    let source = crate::sweep::table::source::RecordSource::new(plan, records);
    match crate::sweep::results::diverged::diverged_report(plan, &source)? {
        None => Ok(()),
        Some(report) => Err(crate::Error::Refused(format!(
            "{what}: {report}; no report was written"
        ))),
    }
}

/// Every rod of `plan`, ticking as `stage`, refused whole as `what` if one diverged.
pub(super) fn run_stage(
    engine: &Engine,
    plan: &SweepPlan,
    (stage, what): (&str, &str),
    observer: &dyn Observer,
) -> Result<Vec<InstanceRecord>> {
    let total = plan.total_instances();
    let records = run_range(
        plan,
        0..total,
        engine,
        &Stage::new(observer, stage, total as u64),
    )?;
    refuse_diverged(plan, &records, what)?;
    Ok(records)
}

pub(super) fn ensembles(
    engine: &Engine,
    cfg: &ReproduceConfig,
    ratio: f64,
    observer: &dyn Observer,
) -> Result<Vec<Ensemble>> {
    let plan = SweepPlan::new(paper_sweep(
        cfg.mc_instances,
        2024,
        cfg.mc_duration_s,
        ratio,
        &[None],
        cfg,
    ))?;
    let records = run_stage(
        engine,
        &plan,
        ("§3 Monte Carlo ensembles", "the Monte Carlo ensembles"),
        observer,
    )?;
    let res = analyse(&plan, &records);
    let points = plan.base.measure_points_m.len();
    Ok(plan
        .groups
        .iter()
        .enumerate()
        .map(|(g, group)| {
            let rec: Vec<_> = records.iter().filter(|r| r.group == g).collect();
            let peaks: Vec<f64> = rec.iter().map(|r| peak_axial(&r.observables)).collect();
            let freq: Vec<f64> = rec
                .iter()
                .map(|r| {
                    let o = &r.observables;
                    o.points[peak_point(o)].axial_frequency_hz
                })
                .collect();
            let fit = res.groups[g].fit.as_ref();
            Ensemble {
                hardness_f: group.params.hardness_f,
                instances: rec.len(),
                peak_axial_velocity_mm_s: summarise(&peaks),
                axial_frequency_hz: summarise(&freq),
                max_radius_mm: (0..points)
                    .map(|k| {
                        summarise(
                            &rec.iter()
                                .map(|r| r.observables.points[k].max_radius_mm)
                                .collect::<Vec<_>>(),
                        )
                    })
                    .collect(),
                fit_b_per_m: fit.map(|f| f.b_per_m),
                fit_b_ci95: fit.and_then(|f| f.b_ci95),
            }
        })
        .collect())
}

pub(super) fn spacing(
    engine: &Engine,
    cfg: &ReproduceConfig,
    ratio: f64,
    observer: &dyn Observer,
) -> Result<Vec<SpacingResult>> {
    let plan = SweepPlan::new(paper_sweep(
        cfg.spacing_instances,
        99,
        cfg.spacing_duration_s,
        ratio,
        &cfg.spacings_m,
        cfg,
    ))?;
    let records = run_stage(
        engine,
        &plan,
        ("stabilizer spacing study", "the spacing study"),
        observer,
    )?;
    Ok(analyse(&plan, &records)
        .spacing_study
        .into_iter()
        .map(|s| SpacingResult {
            // The reproduction's spacing sweep puts hardness on its grid, never draws it.
            hardness_f: s.hardness_f.unwrap_or(f64::NAN),
            spacings_m: s.spacings_m.iter().map(|v| v.as_f64()).collect(),
            exceedance_probability: s.exceedance_probability,
            exceedance_ci95: s.exceedance_ci95,
            recommended_spacing_m: s.recommended_spacing_m.and_then(|r| r.as_f64()),
            jump_rule_spacing_m: s.jump_rule_spacing_m,
        })
        .collect())
}

/// The drill-ahead predictions: groups 1–3 and the trade-off (one run, common random
/// numbers), group 4 from the calibration.
pub(super) fn field_study(
    engine: &Engine,
    cfg: &ReproduceConfig,
    calibration: &Calibration,
    group4: DrillGroup,
    observer: &dyn Observer,
) -> Result<(Vec<FieldPrediction>, Vec<Tradeoff>)> {
    let mut spacings: Vec<f64> = cfg.tradeoff_spacings_m.clone();
    for s in paper::FIELD_SPACINGS_M.iter().flatten() {
        if !spacings.contains(s) {
            spacings.push(*s);
        }
    }
    spacings.sort_by(f64::total_cmp);
    let layouts: Vec<Option<f64>> = spacings.iter().map(|&s| Some(s)).collect();
    let groups = cfg.field.drill(
        engine,
        &field::field_rod(calibration.specific_energy_ratio)?,
        calibration.field_steerability,
        &layouts,
        observer,
    )?;
    let area = calibration.field_cylinder_area_m2;
    let mut field = vec![];
    for s in paper::FIELD_SPACINGS_M {
        let g = match s {
            None => &group4,
            Some(v) => &groups[spacings.iter().position(|&x| x == v).expect("drilled")],
        };
        field.push(field::predict(g, area));
    }
    let listed: Vec<DrillGroup> = groups
        .into_iter()
        .filter(|g| {
            g.spacing_m
                .is_some_and(|s| cfg.tradeoff_spacings_m.contains(&s))
        })
        .collect();
    Ok((field, tradeoff(&listed, &group4)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::plan::SweepPlan;
    use crate::sweep::table::InstanceRecord;

    #[test]
    fn a_diverged_rod_refuses_the_study_naming_it() {
        let file = crate::sweep::schema::parse("[sweep]\ninstances = 3\n", "test").unwrap();
        let plan = SweepPlan::new(file).unwrap();
        let record = |index: u32, diverged_at_s: Option<f64>| InstanceRecord {
            index,
            group: 0,
            drawn: vec![],
            observables: crate::observe::Observables {
                diverged_at_s,
                ..Default::default()
            },
        };
        let healthy = [record(0, None), record(1, None)];
        refuse_diverged(&plan, &healthy, "the ensembles").unwrap();
        let one = [record(0, None), record(1, Some(0.25)), record(2, Some(0.5))];
        let e = refuse_diverged(&plan, &one, "the ensembles")
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("the ensembles: 2 of 3 instances diverged: 2 in group 0 (")
                && e.contains("the first, instance 1 (")
                && e.ends_with("no report was written"),
            "{e}"
        );
        assert!(e.contains("t = 0.2500 s") && e.contains("no report"), "{e}");
    }
}
