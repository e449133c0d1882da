//! What each command's `report.html` says (`html::Page`), from the same values its JSON
//! holds: a sweep's `results.json`, optimize-spacing's `spacing.json`, drill-ahead's
//! `drill.json` (reproduce builds its own page from these parts).

use std::path::Path;

use crate::error::Result;
use crate::report::html::{self, num, Page, Table};
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::ensemble::SweepResults;
use crate::sweep::results::sensitivity::{OutputEntry, SensitivityResults};

/// What ran, as the command knows it.
#[derive(Clone, Debug, Default)]
pub struct RunInfo {
    /// The input file's name and text (a sweep file, a calibration), shown verbatim.
    pub input_name: String,
    pub input_text: String,
    /// "cpu (CPU, 2 threads)", "gpu (…)", "merged from 4 shards".
    pub backend: String,
    pub wall_s: Option<f64>,
    /// What stopped a `[stopping]` sweep, in words.
    pub stopped: Option<String>,
    /// The warnings the run said (plausible ranges, allowed divergence, unresolved steps).
    pub warnings: Vec<String>,
}

fn ran_rows(info: &RunInfo, extra: Vec<(String, String)>) -> Vec<(String, String)> {
    let mut rows = vec![("version".to_string(), html::version())];
    rows.extend(extra);
    rows.push(("backend".into(), info.backend.clone()));
    if let Some(w) = info.wall_s {
        rows.push(("wall time".into(), format!("{w:.1} s")));
    }
    rows
}

/// The page of a complete sweep (or merge) in `dir`, before `results.json` is written.
pub fn sweep(
    dir: &Path,
    plan: &SweepPlan,
    res: &SweepResults,
    sensitivity: Option<&SensitivityResults>,
    info: &RunInfo,
) -> Result<Page> {
    let mut page = Page {
        title: format!("auger sweep: {}", info.input_name),
        subtitle: format!(
            "{} rods over {} grid points, {} diverged",
            res.instances,
            res.groups.len(),
            res.diverged
        ),
        rerun: html::rerun_command(),
        input_name: info.input_name.clone(),
        input_text: info.input_text.clone(),
        ..Default::default()
    };
    for s in &res.spacing_study {
        let at = s
            .spacings_m
            .iter()
            .position(|v| Some(*v) == s.recommended_spacing_m);
        let evidence = at.map_or(String::new(), |k| {
            format!(
                ": P(radius > {} mm) = {} [{}, {}] on {} rods, target at most {}",
                s.radius_limit_mm,
                num(s.exceedance_probability[k], 3),
                num(s.exceedance_ci95[k][0], 3),
                num(s.exceedance_ci95[k][1], 3),
                s.instances[k],
                s.target_probability
            )
        });
        page.verdict.push(format!(
            "Spacing study ({}): recommended {}{evidence}.",
            s.label(),
            s.recommendation
        ));
    }
    if let Some(stopped) = &info.stopped {
        page.verdict.push(stopped.clone());
    }
    if let Some(sens) = sensitivity {
        page.verdict.extend(sensitivity_ranking(sens));
    }
    if page.verdict.is_empty() {
        page.verdict.push(format!(
            "{} rods run; the ensemble statistics per grid point are below.",
            res.instances
        ));
    }
    // The run's own warnings: plausible ranges, an unresolved friction step, allowed divergence;
    // then the grid points past a buckling load.
    page.warnings.extend(info.warnings.iter().cloned());
    page.warnings.extend(res.warnings.iter().cloned());
    if plan.file.sweep.allow_coarse_dt {
        page.warnings.push("allow_coarse_dt: rods above their step limit were run; their results are not converged in the step".into());
    }
    if plan.sensitivity.is_some() {
        page.warnings.push("A Sobol' design's rods are not independent draws: read the ensemble means, not their standard errors.".into());
    }
    let points = &plan.base.measure_points_m;
    let mut header = vec!["grid point".to_string(), "rods (diverged)".into()];
    header.extend(
        points
            .iter()
            .map(|y| format!("max radius at {y} m (mm), mean ± SE")),
    );
    header.push("fit b (1/m), 95 % interval".into());
    let rows = res
        .groups
        .iter()
        .zip(&plan.groups)
        .map(|(r, g)| {
            let mut row = vec![g.label(), format!("{} ({})", r.instances, r.diverged)];
            row.extend((0..points.len()).map(|k| {
                format!(
                    "{} ± {}",
                    num(r.max_radius_mm.mean[k], 1),
                    num(r.max_radius_mm.mean_se[k], 2)
                )
            }));
            row.push(r.fit.as_ref().map_or("n/a".into(), |f| match f.b_ci95 {
                Some([lo, hi]) => format!("{} [{}, {}]", num(f.b_per_m, 4), num(lo, 4), num(hi, 4)),
                None => num(f.b_per_m, 4),
            }));
            row
        })
        .collect();
    page.tables.push(Table {
        caption: "Ensemble statistics per grid point".into(),
        header,
        rows,
    });
    for s in &res.spacing_study {
        page.tables.push(Table {
            caption: format!(
                "Exceedance, {}: P(radius > {} mm anywhere), Wilson 95 % interval",
                s.label(),
                s.radius_limit_mm
            ),
            header: vec![
                "spacing".into(),
                "rods".into(),
                "P".into(),
                "95 % interval".into(),
            ],
            rows: s
                .spacings_m
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    vec![
                        v.as_f64().map_or("none".into(), |x| format!("{x} m")),
                        s.instances[k].to_string(),
                        num(s.exceedance_probability[k], 3),
                        format!(
                            "[{}, {}]",
                            num(s.exceedance_ci95[k][0], 3),
                            num(s.exceedance_ci95[k][1], 3)
                        ),
                    ]
                })
                .collect(),
        });
    }
    let mut figures: Vec<(String, String)> = (0..res.groups.len())
        .map(|g| {
            (
                format!("radius_depth_group{g}.svg"),
                format!(
                    "Max vibration radius against depth, {}",
                    plan.groups[g].label()
                ),
            )
        })
        .collect();
    figures.push((
        "exceedance.svg".into(),
        "Exceedance probability by stabilizer spacing".into(),
    ));
    figures.push((
        "peak_axial_velocity.svg".into(),
        "Histogram of each rod's peak axial vibration velocity".into(),
    ));
    let names: Vec<(&str, &str)> = figures
        .iter()
        .map(|(a, b)| (a.as_str(), b.as_str()))
        .collect();
    page.add_figures(dir, &names)?;
    page.ran = ran_rows(
        info,
        vec![
            ("fingerprint".into(), plan.fingerprint.clone()),
            ("seed".into(), plan.seed.to_string()),
            ("rods".into(), res.instances.to_string()),
        ],
    );
    page.add_files(dir, &["results.json", "report.html"])?;
    page.completion =
        "results.json is written after this page: its presence marks the run complete.".into();
    Ok(page)
}

/// Each output's factors by total index (the first three), in words.
fn sensitivity_ranking(sens: &SensitivityResults) -> Vec<String> {
    let mut out = vec![];
    for gp in &sens.grid_points {
        for o in &gp.outputs {
            let OutputEntry::Indices(o) = o else {
                continue;
            };
            // A factor whose index could not be made is not ranked.
            let mut f: Vec<(&str, f64)> = o
                .factors
                .iter()
                .filter(|x| x.st.is_finite())
                .map(|x| (x.factor.as_str(), x.st))
                .collect();
            f.sort_by(|a, b| b.1.total_cmp(&a.1));
            let top: Vec<String> = f
                .iter()
                .take(3)
                .map(|(n, st)| format!("{n} (ST {})", num(*st, 2)))
                .collect();
            if !top.is_empty() {
                out.push(format!(
                    "Sensitivity of {}{}: {}.",
                    o.output,
                    if gp.label.is_empty() {
                        String::new()
                    } else {
                        format!(" ({})", gp.label)
                    },
                    top.join(", ")
                ));
            }
        }
    }
    out
}

/// The page of a complete `optimize-spacing` search in `dir`, before `spacing.json`.
pub fn optimize(
    dir: &Path,
    plan: &SweepPlan,
    opt: &crate::sweep::optimize::Optimize,
    points: &[crate::sweep::optimize::PointResult],
    info: &RunInfo,
) -> Result<Page> {
    let limit = plan.spacing.radius_limit_mm;
    let mut page = Page {
        title: format!("auger optimize-spacing: {}", info.input_name),
        subtitle: format!(
            "the widest spacing in {}–{} m (every {} m) with P(radius > {limit} mm) at most {}, decided at {} % confidence",
            opt.candidates_m[0],
            opt.candidates_m.last().copied().unwrap_or(f64::NAN),
            opt.resolution_m,
            opt.sequential.target,
            100.0 * opt.sequential.confidence
        ),
        rerun: html::rerun_command(),
        input_name: info.input_name.clone(),
        input_text: info.input_text.clone(),
        ..Default::default()
    };
    page.warnings.extend(info.warnings.iter().cloned());
    for p in points {
        let at = p.recommended_trial().map_or(String::new(), |t| {
            format!(
                ": P = {} [{}, {}] on {} rods",
                num(t.probability, 3),
                num(t.ci[0], 3),
                num(t.ci[1], 3),
                t.rods
            )
        });
        page.verdict.push(format!(
            "{}: recommended {}{at}.",
            p.label, p.recommendation
        ));
        if let Some(list) = p.narrower_above_text() {
            page.warnings.push(format!(
                "{}: narrower spacings exceed the target ({list}): the exceedance is not monotone in the spacing",
                p.label
            ));
        }
        if p.diverged > 0 {
            page.warnings.push(format!(
                "{}: {} rods diverged (allowed by allow_diverged) and were counted as exceeding",
                p.label, p.diverged
            ));
        }
        page.tables.push(Table {
            caption: format!("{}: the spacings tried, in order", p.label),
            header: vec![
                "spacing (m)".into(),
                "rods".into(),
                "exceeding".into(),
                "P".into(),
                "interval (corrected level)".into(),
                "decision".into(),
            ],
            rows: p
                .trials
                .iter()
                .map(|t| {
                    vec![
                        t.spacing_m.to_string(),
                        t.rods.to_string(),
                        t.exceeding.to_string(),
                        num(t.probability, 3),
                        format!("[{}, {}]", num(t.ci[0], 3), num(t.ci[1], 3)),
                        format!("{:?}", t.decision),
                    ]
                })
                .collect(),
        });
    }
    page.add_figures(
        dir,
        &[(
            "spacing.svg",
            "Exceedance at the spacings tried, with the decisions' intervals",
        )],
    )?;
    page.ran = ran_rows(
        info,
        vec![
            ("fingerprint".into(), plan.fingerprint.clone()),
            ("seed".into(), plan.seed.to_string()),
            (
                "rods".into(),
                points.iter().map(|p| p.rods).sum::<u64>().to_string(),
            ),
        ],
    );
    page.add_files(dir, &["spacing.json", "report.html"])?;
    page.completion =
        "spacing.json is written after this page: its presence marks the search complete.".into();
    Ok(page)
}

/// The page of a complete `drill-ahead` study in `dir`, before `drill.json`.
pub fn drill(
    dir: &Path,
    rows: &[crate::drill::economy::Tradeoff],
    // No stabilizers: the depth its holes reach and how many of them were censored.
    (baseline_depth_m, baseline_censored): (&crate::analysis::stats::MeanCi, usize),
    verdict: &str,
    caveats: &[String],
    info: &RunInfo,
    max_length_m: f64,
) -> Result<Page> {
    use crate::drill::economy::depth_text;
    let mut page = Page {
        title: "auger drill-ahead: reachable depth per stabilizer layout".into(),
        subtitle: format!(
            "no stabilizers: {}",
            depth_text(baseline_depth_m, baseline_censored, max_length_m)
        ),
        verdict: vec![verdict.to_string()],
        warnings: info.warnings.iter().chain(caveats).cloned().collect(),
        rerun: html::rerun_command(),
        input_name: info.input_name.clone(),
        input_text: info.input_text.clone(),
        ..Default::default()
    };
    page.tables.push(Table {
        caption:
            "Depth where the holes leave the seam, and what each stabilizer buys (paired holes)"
                .into(),
        header: vec![
            "spacing (m)".into(),
            "depth (m), 95 % interval".into(),
            "holes censored".into(),
            "holes diverged".into(),
            "stabilizers at that depth".into(),
            "gained over none (m), 95 % interval".into(),
            "gained per stabilizer (m)".into(),
        ],
        rows: rows
            .iter()
            .map(|t| {
                vec![
                    t.spacing_m.to_string(),
                    format!(
                        "{}{}",
                        if t.censored > 0 { "≥ " } else { "" },
                        t.depth_m.text(1)
                    ),
                    t.censored.to_string(),
                    t.diverged.to_string(),
                    format!("{:.0}", t.stabilizers),
                    t.gain_m.text(2),
                    num(t.gain_per_stabilizer_m, 2),
                ]
            })
            .collect(),
    });
    page.add_figures(
        dir,
        &[(
            "depth_per_stabilizer.svg",
            "Mean reachable depth and the depth each stabilizer buys, by spacing",
        )],
    )?;
    page.ran = ran_rows(info, vec![]);
    page.add_files(dir, &["drill.json", "report.html"])?;
    page.completion =
        "drill.json is written after this page: its presence marks the study complete.".into();
    Ok(page)
}
