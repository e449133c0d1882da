//! `spacing.json` and `spacing.svg` of `auger optimize-spacing`.

use std::path::Path;

use serde_json::json;

use crate::error::Result;
use crate::output::atomic;
use crate::report::plot;
use crate::sweep::optimize::{Optimize, PointResult};
use crate::sweep::SweepPlan;

/// Writes the plot, then `spacing.json` (last: its presence means the search completed).
pub fn write(
    dir: &Path,
    plan: &SweepPlan,
    opt: &Optimize,
    points: &[PointResult],
    info: &crate::report::pages::RunInfo,
) -> Result<()> {
    let series: Vec<plot::ExceedanceSeries> = points
        .iter()
        .map(|p| {
            let mut levels: Vec<(Option<f64>, f64, [f64; 2])> = p
                .trials
                .iter()
                .map(|t| (Some(t.spacing_m), t.probability, t.ci))
                .collect();
            levels.sort_by(|a, b| a.0.unwrap_or(0.0).total_cmp(&b.0.unwrap_or(0.0)));
            plot::ExceedanceSeries {
                label: p.label.clone(),
                levels,
            }
        })
        .collect();
    plot::exceedance(
        &dir.join("spacing.svg"),
        "exceedance at the spacings tried (whiskers: the decisions' intervals)",
        plan.spacing.radius_limit_mm,
        Some(opt.sequential.target),
        &series,
    )?;
    let s = &opt.sequential;
    let value = json!({
        "radius_limit_mm": plan.spacing.radius_limit_mm,
        "target_probability": s.target,
        "confidence": s.confidence,
        "decision_rule": format!(
            "Wilson interval at level 1 - (1 - confidence)/L per look, L = {} looks of {} rods (cap {}): below the target when its upper end is at most the target, above when its lower end exceeds it, else undecided at the cap (not recommended)",
            s.looks(), s.round, s.max_rods
        ),
        "common_random_numbers": "rod i draws its random values and pick-load perturbation from (seed, i) at every spacing",
        "candidates_m": opt.candidates_m,
        "resolution_m": opt.resolution_m,
        "grid_points": points,
    });
    let page = crate::report::pages::optimize(dir, plan, opt, points, info)?;
    crate::report::html::write(dir, &page)?;
    atomic::write_json(&dir.join("spacing.json"), &value)
}
