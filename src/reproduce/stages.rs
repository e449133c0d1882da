//! The stages: §3's deterministic cases and Monte Carlo ensembles, the spacing study and §4's
//! field groups, each refused whole if one of its rods diverged.

use super::calibrate::{peak_axial, peak_point, Calibration};
use super::field::FieldPrediction;
use super::section3::section3_case;
use super::{config::*, field, paper, results::*};
use crate::analysis::fit::shape_fit;
use crate::analysis::stats::summarise;
use crate::backend::Engine;
use crate::drill::economy::{tradeoff, Tradeoff};
use crate::drill::DrillGroup;
use crate::error::Result;
use crate::progress::{Observer, Stage};
use crate::simulate::simulate;
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::ensemble::analyse;
use crate::sweep::run::{prepare, run_prepared, Prepared};
use crate::sweep::schema::{Design, Distribution, SpacingStudy, SweepFile, SweepSection};
use crate::sweep::table::InstanceRecord;

/// §3's deterministic case at hardness `f` under `preset` and the configuration's bit law.
pub(super) fn deterministic(
    engine: &Engine,
    preset: &str,
    f: f64,
    cfg: &ReproduceConfig,
    ratio: f64,
    observer: &dyn Observer,
) -> Result<Case> {
    let p = section3_case(preset, cfg.section3_bit_law, f, cfg.duration_s, ratio)?;
    let sim = simulate(&p, 1, 25, engine)?;
    observer.say(&format!("  {preset}, f = {f}: {:.1} s wall", sim.wall_s));
    let o = &sim.observables;
    let peak = peak_axial(o);
    let peak_point = peak_point(o);
    Ok(Case {
        hardness_f: f,
        max_radius_mm: o.points.iter().map(|x| x.max_radius_mm).collect(),
        mean_radius_mm: o.points.iter().map(|x| x.mean_radius_mm).collect(),
        radius_variance_mm2: o.points.iter().map(|x| x.radius_variance_mm2).collect(),
        fit: sim.fit.clone(),
        shape: shape_fit(
            &p.measure_points_m,
            &o.points.iter().map(|x| x.max_radius_mm).collect::<Vec<_>>(),
        ),
        peak_axial_velocity_mm_s: peak,
        peak_point,
        axial_frequency_hz: o.points[peak_point].axial_frequency_hz,
        samples: sim.samples,
    })
}

/// The sweep of a §3 stage: the paper's rod (the first of `section3_presets`, with the §3 bit
/// law) in §3's 40 m hole at the calibrated cutting scale, clearance and pick-load noise drawn
/// by Latin hypercube, over the three hardnesses and `spacings`.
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
            preset: cfg.section3_presets[0].clone(),
            instances: instances as i64,
            seed,
            design: Design::LatinHypercube,
            allow_diverged: false,
            allow_coarse_dt: false,
        },
        overrides: [
            ("duration_s".to_string(), Float(duration)),
            ("specific_energy_ratio".to_string(), Float(ratio)),
            (
                "bit_law".to_string(),
                Text(cfg.section3_bit_law.name().into()),
            ),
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

/// Every rod of `plan` on common random numbers, ticking as `stage`, refused whole as `what` if
/// one diverged: rod k of every grid point draws the values and sees the pick loads of rod k of
/// a one-point sweep on the plan's seed, so that differences between grid points can be paired
/// rod by rod (and carry less noise than the points' own spreads). The records are in the
/// plan's order (grid point by grid point, rod k at index point·n + k).
pub(super) fn run_stage(
    engine: &Engine,
    plan: &SweepPlan,
    (stage, what): (&str, &str),
    observer: &dyn Observer,
) -> Result<Vec<InstanceRecord>> {
    let total = plan.total_instances();
    let records = run_prepared(
        plan,
        prepare_common(plan, what)?,
        engine,
        &Stage::new(observer, stage, total as u64),
    )?;
    refuse_diverged(plan, &records, what)?;
    Ok(records)
}

/// Every rod of `plan` drawn and checked on common random numbers (`run_stage`).
fn prepare_common(plan: &SweepPlan, what: &str) -> Result<Prepared> {
    let n = plan.instances_per_group;
    let mut all = Prepared {
        indices: vec![],
        params: vec![],
        drawn: vec![],
        warnings: vec![],
    };
    for (g, group) in plan.groups.iter().enumerate() {
        let mut file = plan.file.clone();
        file.grid = group
            .values
            .iter()
            .map(|(name, v)| {
                let level = v.map_or(toml::Value::String("none".into()), toml::Value::Float);
                (name.clone(), vec![level])
            })
            .collect();
        let point = SweepPlan::new(file)?;
        if point.groups.len() != 1 || point.groups[0].params != group.params {
            return Err(crate::Error::Refused(format!(
                "{what}: grid point {g} could not be run on its own"
            )));
        }
        let p = prepare(&point, 0..n)?;
        all.indices.extend((0..n).map(|k| g as u32 * n + k));
        all.params.extend(p.params);
        all.drawn.extend(p.drawn);
    }
    Ok(all)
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
                rods: rec
                    .iter()
                    .zip(peaks.iter().zip(&freq))
                    .map(|(r, (&peak, &frequency))| RodSample {
                        peak_axial_velocity_mm_s: peak,
                        axial_frequency_hz: frequency,
                        max_radius_mm: r
                            .observables
                            .points
                            .iter()
                            .map(|x| x.max_radius_mm)
                            .collect(),
                    })
                    .collect(),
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
    // Each cell's rods in rod order, by (hardness, spacing) as the study labels its levels.
    let radii = |f: f64, spacing: Option<f64>| -> Vec<f64> {
        let g = plan
            .groups
            .iter()
            .position(|g| g.params.hardness_f == f && g.params.stabilizer_spacing_m == spacing);
        records
            .iter()
            .filter(|r| Some(r.group) == g)
            .map(|r| r.observables.max_radius_any_mm)
            .collect()
    };
    Ok(analyse(&plan, &records)
        .spacing_study
        .into_iter()
        .map(|s| {
            // The reproduction's spacing sweep puts hardness on its grid, never draws it.
            let f = s.hardness_f.unwrap_or(f64::NAN);
            let spacings_m: Vec<Option<f64>> = s.spacings_m.iter().map(|v| v.as_f64()).collect();
            SpacingResult {
                hardness_f: f,
                max_radius_any_mm: spacings_m.iter().map(|&sp| radii(f, sp)).collect(),
                spacings_m,
                exceedance_probability: s.exceedance_probability,
                exceedance_ci95: s.exceedance_ci95,
                recommended_spacing_m: s.recommended_spacing_m.and_then(|r| r.as_f64()),
                jump_rule_spacing_m: s.jump_rule_spacing_m,
            }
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
) -> Result<(Vec<FieldPrediction>, Vec<FieldHoles>, Vec<Tradeoff>)> {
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
    let mut holes = vec![];
    for s in paper::FIELD_SPACINGS_M {
        let g = match s {
            None => &group4,
            Some(v) => &groups[spacings.iter().position(|&x| x == v).expect("drilled")],
        };
        field.push(field::predict(g, area));
        holes.push(FieldHoles {
            spacing_m: g.spacing_m,
            depth_m: g
                .holes
                .iter()
                .map(|h| h.counted().then_some(h.depth_m))
                .collect(),
            still_in_seam: g
                .holes
                .iter()
                .map(|h| h.stop == crate::drill::holes::Stop::StillInSeam)
                .collect(),
        });
    }
    let listed: Vec<DrillGroup> = groups
        .into_iter()
        .filter(|g| {
            g.spacing_m
                .is_some_and(|s| cfg.tradeoff_spacings_m.contains(&s))
        })
        .collect();
    Ok((field, holes, tradeoff(&listed, &group4)))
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

    #[test]
    fn rod_k_of_every_grid_point_shares_its_draws_and_pick_loads() {
        let cfg = ReproduceConfig::quick();
        let spacings = [Some(4.0), None];
        let plan = SweepPlan::new(paper_sweep(5, 7, 2.0, 0.9, &spacings, &cfg)).unwrap();
        assert_eq!(plan.groups.len(), 6);
        let p = prepare_common(&plan, "test").unwrap();
        let n = 5;
        assert_eq!(p.indices, (0..30).collect::<Vec<u32>>());
        let key = |i: usize| {
            (
                p.params[i].seed_lo,
                p.params[i].seed_hi,
                p.params[i].instance,
            )
        };
        for g in 1..6 {
            for k in 0..n {
                let i = g * n + k;
                assert_eq!(p.drawn[i], p.drawn[k], "rod {k} of grid point {g}");
                assert_eq!(key(i), key(k));
            }
        }
        // The rods within a grid point differ, and the grid points' own values are kept.
        assert_ne!(p.drawn[0], p.drawn[1]);
        assert_ne!(key(0), key(1));
        let hardness = |g: usize| plan.groups[g].params.hardness_f;
        assert_ne!(hardness(0), hardness(5));
        assert_ne!(p.params[0].bit_weight_n, p.params[5 * n].bit_weight_n);
        assert_ne!(p.params[0].stabilizer_mask, p.params[n].stabilizer_mask);
        // The plain sweep draws every rod on its own: what the pairing replaces.
        let plain = prepare(&plan, 0..30).unwrap();
        assert_ne!(plain.drawn[n], plain.drawn[0]);
    }
}
