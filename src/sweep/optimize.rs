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
use crate::progress::{Observer, Stage};
use crate::setup::Tables;
use crate::sweep::plan::independent_unit;
use crate::sweep::schema::OptimizeSection;
use crate::sweep::SweepPlan;

/// The most candidate spacings a search may list.
pub const MAX_CANDIDATES: usize = 10_000;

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
        let count = ((hi - lo) / step + 1e-9).floor() + 1.0;
        if count > MAX_CANDIDATES as f64 {
            return Err(Error::invalid(
                "optimize.resolution_m",
                step,
                &format!(
                    "gives {count:.0} candidate spacings over {lo}..{hi} m, more than {MAX_CANDIDATES}; use a coarser resolution"
                ),
            ));
        }
        let count = count as usize;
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

impl Optimize {
    /// Refuses a search whose look (`round` rods run at once) would not fit this machine's
    /// memory, before anything runs.
    pub fn check_memory(&self, plan: &SweepPlan, engine: &Engine) -> Result<()> {
        let round = self.sequential.round as u64;
        let e = crate::sweep::estimate::of_sweep(plan, round, engine);
        match e.shortfall() {
            Some((need, have)) => Err(Error::invalid(
                "optimize.round",
                round,
                &format!(
                    "a look runs that many rods at once and needs about {need:.1} GB of memory, this machine has {have:.1} GB available; lower it"
                ),
            )),
            None => Ok(()),
        }
    }

    /// Every grid point's rod at the narrowest and widest candidate, checked as `sweep` checks
    /// its instances before any runs: refuses one outside the model or above the step limit,
    /// returns the warnings (each field once). The rods' draws are checked again as they run.
    pub fn preflight(&self, plan: &SweepPlan) -> Result<Vec<(&'static str, String)>> {
        let allow_coarse = plan.file.sweep.allow_coarse_dt;
        let step_chosen = plan.file.overrides.contains_key("dt_s");
        let ends = [
            self.candidates_m[0],
            *self.candidates_m.last().expect("candidates"),
        ];
        let mut warnings: Vec<(&'static str, String)> = vec![];
        for g in &plan.groups {
            for spacing in ends {
                let mut p = g.params.clone();
                p.stabilizer_spacing_m = Some(spacing);
                let checked = limits::check(&p, allow_coarse, step_chosen).map_err(|e| {
                    Error::invalid(
                        "rod",
                        format!("of {} at {spacing} m", g.label()),
                        &e.to_string(),
                    )
                })?;
                for w in checked {
                    if !warnings.iter().any(|(f, _)| *f == w.0) {
                        warnings.push(w);
                    }
                }
            }
        }
        Ok(warnings)
    }
}

impl PointResult {
    /// The narrower spacings decided above the target, as "4 m, 6 m"; None where there are
    /// none.
    pub fn narrower_above_text(&self) -> Option<String> {
        let list: Vec<String> = self
            .narrower_above_m
            .iter()
            .map(|s| format!("{s} m"))
            .collect();
        (!list.is_empty()).then(|| list.join(", "))
    }

    /// The trial of the recommended spacing, where there is one.
    pub fn recommended_trial(&self) -> Option<&Trial> {
        self.trials
            .iter()
            .find(|t| Some(t.spacing_m) == self.recommended_spacing_m)
    }
}

/// What a look's rods gave: how many exceeded, the diverged ones (each with its rod index,
/// when and the likely cause) and the warnings of their checks.
#[derive(Default)]
pub struct Look {
    pub exceeding: u32,
    pub diverged: Vec<(u32, f64, String)>,
    pub warnings: Vec<(&'static str, String)>,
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
    /// Rods that diverged (run with `[sweep] allow_diverged`, counted as exceeding).
    pub diverged: u64,
}

/// Runs rods `rods` of grid point `group` at `spacing_m`: how many exceeded (a diverged rod
/// among them, the conservative choice) and which diverged.
pub fn count_exceeding(
    plan: &SweepPlan,
    group: usize,
    spacing_m: f64,
    rods: std::ops::Range<u32>,
    engine: &Engine,
    tables: &Tables<f32>,
    observer: &dyn Observer,
) -> Result<Look> {
    let allow_coarse = plan.file.sweep.allow_coarse_dt;
    let step_chosen = plan.file.overrides.contains_key("dt_s");
    let mut look = Look::default();
    let mut params = Vec::with_capacity(rods.len());
    let mut drawn = Vec::with_capacity(rods.len());
    for i in rods.clone() {
        let mut p = plan.groups[group].params.clone();
        p.stabilizer_spacing_m = Some(spacing_m);
        // Keyed by the rod alone, whatever the spacing: common random numbers.
        let unit = |d: usize| independent_unit(plan.seed, i, d).clamp(1e-12, 1.0 - 1e-12);
        let (p, _) = plan.draw(p, &unit, &format!("rod {i} at {spacing_m} m"))?;
        let warnings = limits::check(&p, allow_coarse, step_chosen)
            .map_err(|e| Error::invalid("rod", format!("{i} at {spacing_m} m"), &e.to_string()))?;
        for w in warnings {
            if !look.warnings.iter().any(|(f, _)| *f == w.0) {
                look.warnings.push(w);
            }
        }
        params.push(InstanceParams::new(&p, plan.seed, i));
        drawn.push(p);
    }
    let limit = plan.spacing.radius_limit_mm;
    let observed = engine.run(tables, &params, &Stage::untracked(observer))?;
    for ((o, i), p) in observed.iter().zip(rods).zip(&drawn) {
        if let Some(at) = o.diverged_at_s {
            look.diverged
                .push((i, at, limits::likely_divergence_cause(p)));
        }
        if o.exceeds(limit) {
            look.exceeding += 1;
        }
    }
    Ok(look)
}

/// Searches every grid point; `observer` is told a line per decision, each rod check's warning
/// once and each allowed divergence, and the rods run after each look (out of the most the
/// search could run), and may stop the search between batches. A diverged rod stops the search with an error unless
/// `[sweep] allow_diverged`, as in `sweep`.
pub fn optimize(
    plan: &SweepPlan,
    opt: &Optimize,
    engine: &Engine,
    observer: &dyn Observer,
) -> Result<Vec<PointResult>> {
    let tables = Tables::<f32>::new(&plan.base);
    let allow_diverged = plan.file.sweep.allow_diverged;
    // The most rods the search can run: every candidate of every grid point to its cap.
    let most =
        plan.groups.len() as u64 * opt.candidates_m.len() as u64 * opt.sequential.max_rods as u64;
    let (mut run_so_far, mut diverged_so_far) = (0u64, 0u64);
    let mut warned: Vec<&'static str> = vec![];
    (0..plan.groups.len())
        .map(|g| {
            let label = plan.groups[g].label();
            let mut diverged = 0u64;
            let mut decide = |spacing: f64| -> Result<Trial> {
                let t = opt.sequential.decide(spacing, &mut |from, to| {
                    let look = count_exceeding(plan, g, spacing, from..to, engine, &tables, observer)?;
                    run_so_far += (to - from) as u64;
                    diverged_so_far += look.diverged.len() as u64;
                    observer.tick(&crate::progress::Tick {
                        stage: "optimize-spacing (rods at most)",
                        done: run_so_far,
                        total: most,
                        diverged: diverged_so_far,
                        chunk: None,
                    });
                    for (field, text) in look.warnings {
                        if !warned.contains(&field) {
                            warned.push(field);
                            observer.warn(&text);
                        }
                    }
                    if let Some((rod, at, cause)) = look.diverged.first() {
                        if !allow_diverged {
                            return Err(Error::invalid(
                                "rod",
                                format!("{rod} of {label} at {spacing} m"),
                                &format!(
                                    "its state diverged at t = {at:.4} s ({cause}); {} of rods {from}..{to} diverged and no spacing.json was written; set [sweep] allow_diverged = true to count diverged rods as exceeding",
                                    look.diverged.len()
                                ),
                            ));
                        }
                        diverged += look.diverged.len() as u64;
                        observer.warn(&format!(
                            "{} rods of {label} at {spacing} m diverged (the first, rod {rod}, at t = {at:.4} s; {cause}); allowed: counted as exceeding",
                            look.diverged.len()
                        ));
                    }
                    Ok(look.exceeding)
                })?;
                observer.say(&format!(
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
                diverged,
            })
        })
        .collect()
}
