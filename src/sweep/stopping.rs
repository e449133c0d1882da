//! A sweep that runs until a stated precision (`[stopping]`): rounds add the next rods to every
//! grid point until each grid point's means and exceedance probability are as precise as the
//! file asks, or the cap is reached.
//!
//! A stopping sweep keys rod k of grid point g by (seed ⊕ g·2³², k) (`SweepPlan::noise_key`), so
//! a round leaves the earlier rods exactly as they were: a run that stops at N rods per grid
//! point has the records, and so the `results.json`, of the same file run with `instances = N`
//! in one round (tested). Round sizes: `sweep.instances` first, then doubling, or `batch` more
//! each round; on the GPU a first round narrower than one device batch would leave it idle, so
//! there the first round is at least `GPU_FIRST_ROUND` rods over all grid points.

use serde::{Deserialize, Serialize};

use crate::analysis::stats::{summarise, wilson95};
use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::progress::{Observer, Stage};
use crate::sweep::outputs::{self, Output};
use crate::sweep::run::{prepare_indices, run_prepared};
use crate::sweep::schema::SweepFile;
use crate::sweep::table::InstanceRecord;
use crate::sweep::SweepPlan;

/// Rods in a GPU sweep's first round, over all grid points, at least.
pub const GPU_FIRST_ROUND: u32 = 8192;

/// The validated `[stopping]` section.
#[derive(Clone, Debug)]
pub struct Stopping {
    pub mean_relative_se: Option<f64>,
    pub probability_ci_half_width: Option<f64>,
    /// With `[sensitivity]`: the widest S1 or ST interval's half width, at most this.
    pub index_ci_half_width: Option<f64>,
    pub outputs: Vec<Output>,
    /// Rods per grid point at most; with `[sensitivity]`, base samples N at most.
    pub max_instances: u32,
    pub batch: Option<u32>,
}

impl Stopping {
    pub fn of(file: &SweepFile, points: usize) -> Result<Option<Self>> {
        let Some(s) = &file.stopping else {
            return Ok(None);
        };
        let positive = |field: &str, v: Option<f64>| -> Result<Option<f64>> {
            match v {
                Some(x) if !(x.is_finite() && x > 0.0) => {
                    Err(Error::invalid(field, x, "must be > 0"))
                }
                other => Ok(other),
            }
        };
        let mean_relative_se = positive("stopping.mean_relative_se", s.mean_relative_se)?;
        let half = positive(
            "stopping.probability_ci_half_width",
            s.probability_ci_half_width,
        )?;
        if half.is_some_and(|h| h >= 0.5) {
            return Err(Error::invalid(
                "stopping.probability_ci_half_width",
                half.unwrap_or_default(),
                "must be below 0.5 (a probability's interval is never wider than 1)",
            ));
        }
        let index_half = positive("stopping.index_ci_half_width", s.index_ci_half_width)?;
        if let Some(sens) = &file.sensitivity {
            if mean_relative_se.is_some() || half.is_some() || index_half.is_none() {
                return Err(Error::invalid(
                    "stopping",
                    "with [sensitivity]",
                    "a sensitivity sweep stops on index_ci_half_width alone",
                ));
            }
            let n = s.max_base_samples;
            if !(n >= sens.base_samples
                && n <= crate::analysis::sobol::MAX_BASE_ROWS as i64
                && n & (n - 1) == 0)
            {
                return Err(Error::invalid(
                    "stopping.max_base_samples",
                    n,
                    &format!(
                        "must be a power of two from base_samples ({}) to {}",
                        sens.base_samples,
                        crate::analysis::sobol::MAX_BASE_ROWS
                    ),
                ));
            }
            if s.batch.is_some() {
                return Err(Error::invalid(
                    "stopping.batch",
                    s.batch.unwrap_or_default(),
                    "a sensitivity sweep doubles N each round (the Sobol' balance): leave batch out",
                ));
            }
            return Ok(Some(Stopping {
                mean_relative_se: None,
                probability_ci_half_width: None,
                index_ci_half_width: index_half,
                outputs: vec![],
                max_instances: n as u32,
                batch: None,
            }));
        }
        if index_half.is_some() {
            return Err(Error::invalid(
                "stopping.index_ci_half_width",
                index_half.unwrap_or_default(),
                "needs a [sensitivity] section",
            ));
        }
        if mean_relative_se.is_none() && half.is_none() {
            return Err(Error::invalid(
                "stopping",
                "no target",
                "give mean_relative_se and/or probability_ci_half_width",
            ));
        }
        let first = file.sweep.instances;
        if !(s.max_instances >= first.max(1) && s.max_instances <= u32::MAX as i64) {
            return Err(Error::invalid(
                "stopping.max_instances",
                s.max_instances,
                &format!("must be at least sweep.instances ({first})"),
            ));
        }
        let batch = match s.batch {
            None => None,
            Some(b) if b >= 1 && b <= u32::MAX as i64 => Some(b as u32),
            Some(b) => return Err(Error::invalid("stopping.batch", b, "must be at least 1")),
        };
        if file.sweep.design == crate::sweep::schema::Design::LatinHypercube {
            return Err(Error::invalid(
                "sweep.design",
                "latin-hypercube",
                "a stopping sweep adds rods, which a Latin hypercube's strata cannot take: use monte-carlo",
            ));
        }
        Ok(Some(Stopping {
            mean_relative_se,
            probability_ci_half_width: half,
            index_ci_half_width: None,
            outputs: outputs::parse("stopping.outputs", &s.outputs, points)?,
            max_instances: s.max_instances as u32,
            batch,
        }))
    }

    fn next(&self, n: u32) -> u32 {
        let grown = match self.batch {
            Some(b) => n.saturating_add(b),
            None => n.saturating_mul(2),
        };
        grown.min(self.max_instances)
    }
}

/// One round's outcome: the rods per grid point and the worst precision over the grid points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Round {
    /// Rods per grid point (with `[sensitivity]`, the design's runs).
    pub instances_per_group: u32,
    /// With `[sensitivity]`: the base samples N of this round.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_samples: Option<u32>,
    /// With `[sensitivity]`: the widest half interval of any S1 or ST.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worst_index_ci_half_width: Option<f64>,
    /// The largest standard error over mean, over grid points and outputs.
    pub worst_mean_relative_se: Option<f64>,
    /// The largest Wilson 95 % half width of the exceedance probability.
    pub worst_probability_ci_half_width: Option<f64>,
    pub targets_met: bool,
}

impl std::fmt::Display for Round {
    /// "64 rods per grid point, worst SE/mean 0.0258, worst half width 0.0283".
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.base_samples {
            Some(n) => write!(
                f,
                "N = {n} ({} runs per grid point)",
                self.instances_per_group
            )?,
            None => write!(f, "{} rods per grid point", self.instances_per_group)?,
        }
        for (name, v) in [
            ("worst SE/mean", self.worst_mean_relative_se),
            ("worst half width", self.worst_probability_ci_half_width),
            ("worst index half width", self.worst_index_ci_half_width),
        ] {
            if let Some(v) = v {
                write!(f, ", {name} {v:.4}")?;
            }
        }
        Ok(())
    }
}

/// `round.json`: the last complete round of a `[stopping]` sweep still running, labelled as
/// partial (`final: false`), so it is never read as `results.json`.
#[derive(Serialize)]
pub struct PartialRound<'a> {
    #[serde(rename = "final")]
    pub r#final: bool,
    pub results: &'a crate::sweep::results::ensemble::SweepResults,
    pub stopping: &'a StoppingReport,
}

/// What ended a `[stopping]` sweep: its precision targets met, or its cap reached; `running`
/// while a round's outputs are partial (`round.json`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StoppedBy {
    Targets,
    Cap,
    Running,
}

impl std::fmt::Display for StoppedBy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            StoppedBy::Targets => "targets",
            StoppedBy::Cap => "cap",
            StoppedBy::Running => "running",
        })
    }
}

/// What `stopping.json` says.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoppingReport {
    pub mean_relative_se_target: Option<f64>,
    pub probability_ci_half_width_target: Option<f64>,
    pub index_ci_half_width_target: Option<f64>,
    pub max_instances: u32,
    pub rounds: Vec<Round>,
    pub stopped_by: StoppedBy,
}

/// The precision of every grid point's statistics in `records`, against the targets.
pub fn precision(plan: &SweepPlan, stop: &Stopping, records: &[InstanceRecord]) -> Round {
    let limit = plan.spacing.radius_limit_mm;
    let mut worst_se: Option<f64> = None;
    let mut worst_half: Option<f64> = None;
    for g in 0..plan.groups.len() {
        let rods: Vec<&InstanceRecord> = records.iter().filter(|r| r.group == g).collect();
        if stop.mean_relative_se.is_some() {
            for o in &stop.outputs {
                let v: Vec<f64> = rods
                    .iter()
                    .filter(|r| !r.observables.diverged())
                    .map(|r| o.value(&r.observables, limit))
                    .collect();
                let s = summarise(&v);
                // No rods, one rod or a zero mean: not yet measurable, so not met.
                let rel = if v.len() > 1 && s.mean != 0.0 {
                    s.mean_se / s.mean.abs()
                } else {
                    f64::INFINITY
                };
                worst_se = Some(worst_se.map_or(rel, |w: f64| w.max(rel)));
            }
        }
        if stop.probability_ci_half_width.is_some() {
            let k = rods.iter().filter(|r| r.observables.exceeds(limit)).count() as u64;
            let [lo, hi] = wilson95(k, rods.len() as u64);
            let half = 0.5 * (hi - lo);
            worst_half = Some(worst_half.map_or(half, |w: f64| w.max(half)));
        }
    }
    let met = |worst: Option<f64>, target: Option<f64>| match (worst, target) {
        (Some(w), Some(t)) => w <= t,
        _ => true,
    };
    Round {
        instances_per_group: plan.instances_per_group,
        base_samples: None,
        worst_index_ci_half_width: None,
        worst_mean_relative_se: worst_se,
        worst_probability_ci_half_width: worst_half,
        targets_met: met(worst_se, stop.mean_relative_se)
            && met(worst_half, stop.probability_ci_half_width),
    }
}

/// What is called after each round that is not the last: its plan, records and report.
pub type AfterRound<'a> =
    dyn FnMut(&SweepPlan, &[InstanceRecord], &StoppingReport) -> Result<()> + 'a;

/// The widest half interval of every S1 and ST in the sensitivity analysis of `records`
/// (infinite where a grid point's design is incomplete).
fn worst_index_half_width(plan: &SweepPlan, records: &[InstanceRecord]) -> f64 {
    let Some(analyses) = crate::sweep::results::sensitivity::analyses(plan, records) else {
        return f64::INFINITY;
    };
    let mut worst = 0.0f64;
    for result in analyses.iter().flatten() {
        let Ok(o) = result else {
            return f64::INFINITY;
        };
        for e in o.analysis.s1.iter().chain(&o.analysis.st) {
            let half = 0.5 * (e.ci[1] - e.ci[0]);
            // An interval that could not be made is not narrow.
            worst = worst.max(if half.is_finite() {
                half
            } else {
                f64::INFINITY
            });
        }
    }
    worst
}

/// Runs rounds until the targets or the cap; `after_round` gets each complete round's plan,
/// records (in index order) and report, to write its partial outputs; `observer` may stop the
/// rounds between batches.
pub fn run(
    file: &SweepFile,
    stop: &Stopping,
    engine: &Engine,
    observer: &dyn Observer,
    after_round: &mut AfterRound,
) -> Result<(SweepPlan, Vec<InstanceRecord>, StoppingReport)> {
    let mut report = StoppingReport {
        mean_relative_se_target: stop.mean_relative_se,
        probability_ci_half_width_target: stop.probability_ci_half_width,
        index_ci_half_width_target: stop.index_ci_half_width,
        max_instances: stop.max_instances,
        rounds: vec![],
        stopped_by: StoppedBy::Running,
    };
    let sensitivity = file.sensitivity.as_ref().map(|s| s.base_samples as u32);
    let groups = SweepPlan::new(resized(file, sensitivity.unwrap_or(1)))?
        .groups
        .len() as u32;
    // The size: rods per grid point, or with [sensitivity] the base samples N.
    let mut n = match sensitivity {
        Some(base) => base,
        None => (file.sweep.instances.max(1) as u32).min(stop.max_instances),
    };
    if sensitivity.is_none() && engine.is_gpu() && stop.batch.is_none() {
        n = n
            .max(GPU_FIRST_ROUND.div_ceil(groups))
            .min(stop.max_instances);
    }
    // A rod's run k within its grid point does not change between rounds (Saltelli rows are
    // appended, Monte Carlo rods too); its index g·per + k moves with the layout's width `per`.
    let mut records: Vec<InstanceRecord> = vec![];
    let mut done = 0u32;
    loop {
        let plan = SweepPlan::new(resized(file, n))?;
        let per = plan.instances_per_group;
        let new: Vec<u32> = (0..groups)
            .flat_map(|g| (done..per).map(move |k| g * per + k))
            .collect();
        let prepared = prepare_indices(&plan, new)?;
        for r in &mut records {
            r.index = r.group as u32 * per + r.index % done;
        }
        records.extend(run_prepared(
            &plan,
            prepared,
            engine,
            &Stage::untracked(observer),
        )?);
        records.sort_by_key(|r| r.index);
        done = per;
        let mut round = precision(&plan, stop, &records);
        if let Some(target) = stop.index_ci_half_width {
            let worst = worst_index_half_width(&plan, &records);
            round.worst_index_ci_half_width = Some(worst);
            round.base_samples = Some(n);
            round.targets_met = worst <= target;
        }
        let met = round.targets_met;
        report.rounds.push(round);
        if met || n >= stop.max_instances {
            report.stopped_by = if met {
                StoppedBy::Targets
            } else {
                StoppedBy::Cap
            };
            return Ok((plan, records, report));
        }
        after_round(&plan, &records, &report)?;
        n = match sensitivity {
            Some(_) => (n * 2).min(stop.max_instances),
            None => stop.next(n),
        };
    }
}

/// The file at size `n`: `n` rods per grid point, or with `[sensitivity]` N = `n`.
pub fn resized(file: &SweepFile, n: u32) -> SweepFile {
    let mut f = file.clone();
    match &mut f.sensitivity {
        Some(s) => s.base_samples = n as i64,
        None => f.sweep.instances = n as i64,
    }
    f
}
