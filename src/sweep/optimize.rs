//! `auger optimize-spacing`: per grid point, the widest uniform stabilizer spacing whose
//! exceedance probability is at most the target, decided sequentially (`analysis::sequential`)
//! on rods run by the engine.
//!
//! Common random numbers: rod i draws its `[random.*]` values and its pick-load perturbation
//! from (seed, i) alone, so it is the same rod at every spacing it runs at, and differences
//! between spacings are not sampling noise.

use serde::Serialize;

use crate::analysis::sequential::{search, Decision, Sequential, Trial};
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::instance::InstanceParams;
use crate::model::limits;
use crate::setup::Tables;
use crate::sweep::plan::independent_unit;
use crate::sweep::schema::OptimizeSection;
use crate::sweep::SweepPlan;

/// The validated `[optimize]` section.
#[derive(Clone, Debug)]
pub struct Optimize {
    pub candidates_m: Vec<f64>,
    pub resolution_m: f64,
    pub sequential: Sequential,
    pub lookahead: usize,
}

impl Optimize {
    /// From the plan's `[optimize]` and `[spacing_study]`; errors name the field.
    pub fn of(plan: &SweepPlan) -> Result<Self> {
        let Some(o) = &plan.file.optimize else {
            return Err(Error::invalid(
                "optimize",
                "missing",
                "optimize-spacing needs an [optimize] section (min_spacing_m, max_spacing_m, resolution_m)",
            ));
        };
        let OptimizeSection {
            min_spacing_m: lo,
            max_spacing_m: hi,
            resolution_m: step,
            ..
        } = *o;
        if plan.base.stabilizer_positions_m.is_some() {
            return Err(Error::invalid(
                "overrides.stabilizer_positions_m",
                "a layout",
                "optimize-spacing searches uniform spacings: leave the explicit layout out",
            ));
        }
        if plan.file.grid.contains_key("stabilizer_spacing_m") {
            return Err(Error::invalid(
                "grid.stabilizer_spacing_m",
                "a grid axis",
                "optimize-spacing chooses the spacing: leave it off the grid",
            ));
        }
        if !(lo.is_finite() && lo > 0.0) {
            return Err(Error::invalid("optimize.min_spacing_m", lo, "must be > 0"));
        }
        if !(hi.is_finite() && hi > lo) {
            return Err(Error::invalid(
                "optimize.max_spacing_m",
                hi,
                "must exceed min_spacing_m",
            ));
        }
        if !(step.is_finite() && step > 0.0 && step <= hi - lo) {
            return Err(Error::invalid(
                "optimize.resolution_m",
                step,
                &format!("must be > 0 and at most the range ({} m)", hi - lo),
            ));
        }
        let count = ((hi - lo) / step + 1e-9).floor() as usize + 1;
        let candidates_m = (0..count).map(|k| lo + k as f64 * step).collect();
        let positive = |field: &str, v: i64| -> Result<u32> {
            u32::try_from(v)
                .ok()
                .filter(|&x| x > 0)
                .ok_or_else(|| Error::invalid(field, v, "must be a positive count"))
        };
        let sequential = Sequential {
            target: plan.spacing.target_probability,
            confidence: o.confidence,
            round: positive("optimize.round", o.round)?,
            max_rods: positive("optimize.max_rods", o.max_rods)?,
        };
        sequential.validate("optimize")?;
        let lookahead = usize::try_from(o.lookahead)
            .map_err(|_| Error::invalid("optimize.lookahead", o.lookahead, "must be >= 0"))?;
        Ok(Optimize {
            candidates_m,
            resolution_m: step,
            sequential,
            lookahead,
        })
    }
}

/// One grid point's search.
#[derive(Clone, Debug, Serialize)]
pub struct PointResult {
    pub group: usize,
    pub label: String,
    pub grid: std::collections::BTreeMap<String, Option<f64>>,
    /// The widest spacing decided below the target; None when even the narrowest was not.
    pub recommended_spacing_m: Option<f64>,
    pub recommendation: String,
    /// Narrower spacings than the recommended one that were decided above the target: the
    /// exceedance is not monotone in the spacing, so a layout that misses the recommended
    /// spacing is not safe for being narrower.
    pub narrower_above_m: Vec<f64>,
    /// Every spacing tried, in the order tried.
    pub trials: Vec<Trial>,
    /// Rods run over all spacings tried.
    pub rods: u64,
    /// What a fixed grid over every candidate would need for intervals as narrow as the
    /// widest-decided one here: candidates × the most rods any tried spacing used.
    pub fixed_grid_rods: u64,
}

/// Runs rods `rods` of grid point `group` at `spacing_m`; how many exceeded (a
/// diverged rod counts as exceeding, the conservative choice).
pub fn count_exceeding(
    plan: &SweepPlan,
    group: usize,
    spacing_m: f64,
    rods: std::ops::Range<u32>,
    engine: &Engine,
    tables: &Tables<f32>,
) -> Result<u32> {
    let allow_coarse = plan.file.sweep.allow_coarse_dt;
    let step_chosen = plan.file.overrides.contains_key("dt_s");
    let mut params = Vec::with_capacity(rods.len());
    for i in rods {
        let mut p = plan.groups[group].params.clone();
        p.stabilizer_spacing_m = Some(spacing_m);
        // Keyed by the rod alone, whatever the spacing: common random numbers.
        let unit = |d: usize| independent_unit(plan.seed, i, d).clamp(1e-12, 1.0 - 1e-12);
        let (p, _) = plan.draw(p, &unit, &format!("rod {i} at {spacing_m} m"))?;
        limits::check(&p, allow_coarse, step_chosen)
            .map_err(|e| Error::invalid("rod", format!("{i} at {spacing_m} m"), &e.to_string()))?;
        params.push(InstanceParams::new(&p, plan.seed, i));
    }
    let limit = plan.spacing.radius_limit_mm;
    Ok(engine
        .run(tables, &params, &|_| {})?
        .iter()
        .filter(|o| o.exceeds(limit))
        .count() as u32)
}

/// Searches every grid point; `log` gets a line per decision.
pub fn optimize(
    plan: &SweepPlan,
    opt: &Optimize,
    engine: &Engine,
    log: &(dyn Fn(&str) + Sync),
) -> Result<Vec<PointResult>> {
    let tables = Tables::<f32>::new(&plan.base);
    (0..plan.groups.len())
        .map(|g| {
            let label = plan.groups[g].label();
            let mut decide = |spacing: f64| -> Result<Trial> {
                let t = opt.sequential.decide(spacing, &mut |from, to| {
                    count_exceeding(plan, g, spacing, from..to, engine, &tables)
                })?;
                log(&format!(
                    "  {label}: {spacing} m: {}/{} exceed, interval [{:.3}, {:.3}] -> {:?}",
                    t.exceeding, t.rods, t.ci[0], t.ci[1], t.decision
                ));
                Ok(t)
            };
            let found = search(&opt.candidates_m, opt.lookahead, &mut decide)?;
            let rods = found.trials.iter().map(|t| t.rods as u64).sum();
            let most = found
                .trials
                .iter()
                .map(|t| t.rods as u64)
                .max()
                .unwrap_or(0);
            let recommended = found.recommended.map(|i| opt.candidates_m[i]);
            let recommendation = match recommended {
                Some(s) if s == *opt.candidates_m.last().expect("candidates") => {
                    format!("{s} m, the widest in the range (wider spacings were not tried)")
                }
                Some(s) => format!("{s} m"),
                None => format!(
                    "none: even {} m was not shown to keep P(radius > {} mm) at most {}",
                    opt.candidates_m[0], plan.spacing.radius_limit_mm, opt.sequential.target
                ),
            };
            let mut narrower_above_m: Vec<f64> = found
                .trials
                .iter()
                .filter(|t| {
                    t.decision == Decision::Above && recommended.is_some_and(|r| t.spacing_m < r)
                })
                .map(|t| t.spacing_m)
                .collect();
            narrower_above_m.sort_by(f64::total_cmp);
            Ok(PointResult {
                group: g,
                narrower_above_m,
                label,
                grid: plan.groups[g].values.iter().cloned().collect(),
                recommended_spacing_m: recommended,
                recommendation,
                trials: found.trials,
                rods,
                fixed_grid_rods: opt.candidates_m.len() as u64 * most,
            })
        })
        .collect()
}
