//! `auger reproduce`: the paper's §3 simulations and §4 field experiment, calibrated on stated
//! numbers (`calibrate.rs`) and predicted elsewhere, with every comparison's error.

pub mod bracket;
pub mod calibrate;
pub mod calibration_file;
pub mod field;
pub mod page;
pub mod paper;
pub mod report;

use serde::Serialize;

use crate::analysis::fit::ExpFit;
use crate::analysis::stats::{summarise, Summary};
use crate::backend::Engine;
use crate::drill::economy::{tradeoff, Tradeoff};
use crate::drill::{DrillGroup, HoleCourse};
use crate::error::Result;
use crate::progress::{Observer, Stage};
use crate::simulate::{simulate, Sample};
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::ensemble::analyse;
use crate::sweep::run::run_range;
use crate::sweep::schema::{Design, Distribution, SpacingStudy, SweepFile, SweepSection};
use crate::sweep::table::InstanceRecord;
use calibrate::{paper_case, peak_axial, peak_point, Calibration};
use field::{FieldModel, FieldPrediction};

/// How big the reproduction is. `full` is the paper's setup; `quick` is the test's.
#[derive(Clone, Debug, Serialize)]
pub struct ReproduceConfig {
    /// §3's deterministic cases (and the calibration): the paper's 10 s.
    pub duration_s: f64,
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

fn row(quantity: String, paper: f64, auger: Option<f64>, role: Role) -> Row {
    Row {
        quantity,
        paper,
        auger,
        relative_error: auger.map(|a| (a - paper) / paper),
        role,
    }
}

fn deterministic(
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

/// The sweep of a §3 stage: the paper's rod at the calibrated cutting scale, clearance and
/// pick-load noise drawn by Latin hypercube, over the three hardnesses and `spacings`.
fn paper_sweep(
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
fn refuse_diverged(plan: &SweepPlan, records: &[InstanceRecord], what: &str) -> Result<()> {
    let diverged: Vec<&InstanceRecord> = records
        .iter()
        .filter(|r| r.observables.diverged())
        .collect();
    let Some(first) = diverged.first() else {
        return Ok(());
    };
    let (p, _) = plan.instance(first.index)?;
    Err(crate::Error::invalid(
        what,
        format!("{} of {} rods diverged", diverged.len(), records.len()),
        &format!(
            "the first, instance {} ({}), at t = {:.4} s ({}); no report was written",
            first.index,
            plan.describe(first.index, &first.drawn),
            first.observables.diverged_at_s.unwrap_or(f64::NAN),
            crate::model::limits::likely_divergence_cause(&p)
        ),
    ))
}

/// Every rod of `plan`, ticking as `stage`, refused whole as `what` if one diverged.
fn run_stage(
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

fn ensembles(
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

fn spacing(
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

/// Strictly falling along the list (each next value smaller).
fn falls(v: &[f64]) -> bool {
    v.windows(2).all(|w| w[1] < w[0])
}

fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn claims(
    det: &[Case],
    mc: &[Ensemble],
    spacing: &[SpacingResult],
    field: &[FieldPrediction],
) -> Vec<Claim> {
    let mut c = vec![];
    let bs: Vec<f64> = det
        .iter()
        .map(|d| d.fit.as_ref().map_or(f64::NAN, |f| f.b_per_m))
        .collect();
    c.push(Claim {
        verdict: None,
        claim: "the maximum radius grows exponentially with depth (fit b > 0 at every f)".into(),
        holds: bs.iter().all(|&b| b > 0.0),
        evidence: format!("b = {} /m at f = 4.65 / 3.7 / 2.7", fmt(&bs)),
    });
    let smallest = det
        .iter()
        .all(|d| d.max_radius_mm[1..].iter().all(|&r| r > d.max_radius_mm[0]));
    c.push(Claim {
        verdict: None,
        claim: "measure point 1 (4 m) has the smallest maximum radius".into(),
        holds: smallest,
        evidence: det
            .iter()
            .map(|d| format!("f = {}: {}", d.hardness_f, fmt(&d.max_radius_mm)))
            .collect::<Vec<_>>()
            .join("; "),
    });
    let mean_r: Vec<f64> = mc
        .iter()
        .map(|e| e.max_radius_mm.iter().map(|s| s.mean).sum::<f64>() / e.max_radius_mm.len() as f64)
        .collect();
    c.push(Claim {
        verdict: None,
        claim: "the vibration radius falls with f (Monte Carlo mean over the points)".into(),
        holds: falls(&mean_r),
        evidence: format!("{} mm at f = 4.65 / 3.7 / 2.7", fmt(&mean_r)),
    });
    let peaks: Vec<f64> = det.iter().map(|d| d.peak_axial_velocity_mm_s).collect();
    c.push(Claim {
        verdict: None,
        claim: "the peak axial vibration velocity falls with f".into(),
        holds: falls(&peaks),
        evidence: format!("{} mm/s (deterministic)", fmt(&peaks)),
    });
    let freq: Vec<f64> = mc.iter().map(|e| e.axial_frequency_hz.mean).collect();
    c.push(Claim {
        verdict: None,
        claim: "the axial vibration frequency falls with f (Monte Carlo mean)".into(),
        holds: falls(&freq),
        evidence: format!("{} Hz", fmt(&freq)),
    });
    let rec: Vec<f64> = spacing
        .iter()
        .map(|s| s.recommended_spacing_m.unwrap_or(0.0))
        .collect();
    c.push(Claim {
        verdict: None,
        claim:
            "the recommended spacing widens as f falls (never narrower, wider at 2.7 than at 4.65)"
                .into(),
        holds: rec.windows(2).all(|w| w[1] >= w[0]) && rec.last() > rec.first(),
        evidence: format!("{} m (0: none qualifies)", fmt(&rec)),
    });
    let depth: Vec<f64> = field.iter().map(|g| g.depth_m.mean).collect();
    c.push(Claim {
        verdict: None,
        claim: "the field depth falls as the stabilizer spacing widens (4, 6, 8 m, none)".into(),
        holds: depth.windows(2).all(|w| w[1] < w[0]),
        evidence: format!(
            "{} m (drill-ahead means; censored holes: {})",
            fmt(&depth),
            field
                .iter()
                .map(|g| g.censored.to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    });
    c
}

/// The drill-ahead predictions: groups 1–3 and the trade-off (one run, common random
/// numbers), group 4 from the calibration.
fn field_study(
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

#[cfg(test)]
mod tests {
    use super::*;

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
            e.starts_with("invalid the ensembles = 2 of 3 rods diverged: the first, instance 1"),
            "{e}"
        );
        assert!(e.contains("t = 0.2500 s") && e.contains("no report"), "{e}");
    }
}
