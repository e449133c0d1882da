//! A sweep's ensemble results, typed: per group the statistics of every observable and the
//! ensemble fit, and the spacing studies. `SweepResults` is the schema of `results.json`: it
//! is written from these fields and read back into them, never through string keys.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::fit::{ExpFit, FitPasses};
use crate::analysis::spacing::{study, SpacingCell, SpacingStudy};
use crate::analysis::stats::Summary;
use crate::analysis::streamed::Summaries;
use crate::error::Result;
use crate::model::step_error::{step_error_drawn, StepError};
use crate::output::json::nan_as_null;
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::buckling::SweepBuckling;
use crate::sweep::table::source::{RecordSource, TableSource};
use crate::sweep::table::InstanceRecord;

/// One statistic's values over the measure points (or over one value, for rod-wide ones).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerPoint {
    #[serde(with = "nan_as_null")]
    pub mean: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub std: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p5: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p50: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p95: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub mean_se: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p5_se: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p50_se: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub p95_se: Vec<f64>,
}

impl PerPoint {
    fn of(s: &[Summary]) -> Self {
        let f = |g: fn(&Summary) -> f64| s.iter().map(g).collect::<Vec<f64>>();
        PerPoint {
            mean: f(|x| x.mean),
            std: f(|x| x.std),
            p5: f(|x| x.p5),
            p50: f(|x| x.p50),
            p95: f(|x| x.p95),
            mean_se: f(|x| x.mean_se),
            p5_se: f(|x| x.p5_se),
            p50_se: f(|x| x.p50_se),
            p95_se: f(|x| x.p95_se),
        }
    }
}

/// One grid point's statistics over its healthy (not diverged) rods.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroupResult {
    /// Null where the rods draw their own (instances.csv has each one's).
    pub hardness_f: Option<f64>,
    /// The uniform spacing; null for no stabilizers, or for an explicit layout (then given
    /// by `stabilizer_positions_m`).
    pub spacing_m: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stabilizer_positions_m: Option<Vec<f64>>,
    /// Every grid axis's value (null: no stabilizers).
    pub grid: BTreeMap<String, Option<f64>>,
    pub instances: usize,
    pub diverged: usize,
    pub measure_points_m: Vec<f64>,
    pub max_radius_mm: PerPoint,
    pub peak_axial_velocity_mm_s: PerPoint,
    pub contact_fraction: PerPoint,
    pub impacts: PerPoint,
    /// One value: the radius anywhere on the rod.
    pub max_radius_any_mm: PerPoint,
    /// The ensemble fit over every healthy (instance, point) pair.
    pub fit: Option<ExpFit>,
}

/// `results.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    pub fingerprint: String,
    pub seed: u64,
    pub instances: usize,
    pub diverged: usize,
    /// The randomised parameters, in the order of the instance table's drawn columns.
    pub random: Vec<String>,
    pub groups: Vec<GroupResult>,
    pub spacing_study: Vec<SpacingStudy>,
    /// The step error the convergence study measured for runs like this one, or why it does
    /// not speak for it (`model::step_error`).
    #[serde(default)]
    pub step_error: StepError,
    /// Each grid point's weight on bit against its rods' buckling loads.
    #[serde(default)]
    pub buckling: SweepBuckling,
    /// One line per grid point whose rods pass a buckling load (`buckling`'s warnings).
    #[serde(default)]
    pub warnings: Vec<String>,
}

/// The statistics of a complete set of records in memory (`analyse_table` over them).
pub fn analyse(plan: &SweepPlan, records: &[InstanceRecord]) -> SweepResults {
    analyse_table(plan, &RecordSource::new(plan, records)).expect("records in memory read")
}

/// The per-point statistics `results.json` gives, in its order.
const SUMMARISED: [&str; 4] = [
    "max_radius_mm",
    "peak_axial_velocity_mm_s",
    "contact_fraction",
    "impacts",
];

/// The statistics of the complete instance table, read from `source` column by column over
/// passes (`analysis::streamed`): exact, and in memory that does not grow with the rods.
/// Diverged instances are left out of every statistic and fit; the spacing study counts them
/// as exceeding.
pub fn analyse_table(plan: &SweepPlan, source: &dyn TableSource) -> Result<SweepResults> {
    let table = source.table();
    let points = &plan.base.measure_points_m;
    let (n_points, n_groups) = (points.len(), plan.groups.len());
    let limit = plan.spacing.radius_limit_mm;
    let column = |name: &str| table.position(name).expect("a column of the table");
    // Sample (j, g): column j of `summarised` over group g's healthy rods.
    let mut summarised: Vec<usize> = vec![];
    for field in SUMMARISED {
        summarised.extend((0..n_points).map(|k| table.point_column(k, field)));
    }
    let any = column("max_radius_any_mm");
    summarised.push(any);
    let diverged_at = column("diverged_at_s");
    let mut wanted = summarised.clone();
    wanted.push(diverged_at);
    let mut summaries = Summaries::new(summarised.len() * n_groups);
    let mut fits = vec![FitPasses::default(); n_groups];
    let mut counted = vec![0u64; n_groups];
    let mut diverged = vec![0u64; n_groups];
    let mut exceeding = vec![0u64; n_groups];
    let mut first = true;
    while first || summaries.needs_pass() || fits.iter().any(FitPasses::needs_pass) {
        let summarising = summaries.needs_pass();
        let fitting: Vec<bool> = fits.iter().map(FitPasses::needs_pass).collect();
        source.scan(&wanted, &mut |rows| {
            let group = rows.columns[1].ints();
            let values: Vec<&[Option<f64>]> = summarised
                .iter()
                .map(|&c| rows.columns[c].reals())
                .collect();
            let (div, any) = (rows.columns[diverged_at].reals(), rows.columns[any].reals());
            for i in 0..rows.len() {
                let g = group[i] as usize;
                if first {
                    counted[g] += 1;
                    diverged[g] += div[i].is_some() as u64;
                    let radius = any[i].unwrap_or(f64::NAN);
                    exceeding[g] += crate::observe::exceeds(div[i].is_some(), radius, limit) as u64;
                }
                if summarising {
                    for (j, v) in values.iter().enumerate() {
                        if let Some(v) = v[i] {
                            summaries.feed(j * n_groups + g, v);
                        }
                    }
                }
                if fitting[g] && div[i].is_none() {
                    // Every healthy (instance, point) pair, instance by instance; the first
                    // `n_points` summarised columns are the points' max radius.
                    for (k, y) in points.iter().enumerate() {
                        fits[g].feed(*y, values[k][i].unwrap_or(f64::NAN));
                    }
                }
            }
            Ok(())
        })?;
        first = false;
        if summarising {
            summaries.end_pass();
        }
        for (f, fitting) in fits.iter_mut().zip(fitting) {
            if fitting {
                f.end_pass();
            }
        }
    }
    let summaries = summaries.finish();
    let sample = |j: usize, g: usize| summaries[j * n_groups + g].clone();
    let per_point = |field: usize, g: usize| -> Vec<Summary> {
        (0..n_points)
            .map(|k| sample(field * n_points + k, g))
            .collect()
    };
    let mut groups = vec![];
    let mut cells = vec![];
    for (g, group) in plan.groups.iter().enumerate() {
        let radius = per_point(0, g);
        cells.push(SpacingCell {
            spacing_m: group.params.stabilizer_spacing_m,
            exceeding: exceeding[g],
            counted: counted[g],
            // NaN where every rod diverged: the jump rule then finds no jump.
            mean_max_radius_mm: radius.iter().map(|s| s.mean).collect(),
        });
        groups.push(GroupResult {
            hardness_f: plan.group_hardness(g),
            spacing_m: group.params.stabilizer_spacing_m,
            stabilizer_positions_m: group.params.stabilizer_positions_m.clone(),
            grid: group.values.iter().cloned().collect(),
            instances: counted[g] as usize,
            diverged: diverged[g] as usize,
            measure_points_m: points.clone(),
            max_radius_mm: PerPoint::of(&radius),
            peak_axial_velocity_mm_s: PerPoint::of(&per_point(1, g)),
            contact_fraction: PerPoint::of(&per_point(2, g)),
            impacts: PerPoint::of(&per_point(3, g)),
            max_radius_any_mm: PerPoint::of(&[sample(SUMMARISED.len() * n_points, g)]),
            fit: fits[g].finish(),
        });
    }
    let buckling = crate::sweep::results::buckling::check(plan, source)?;
    Ok(SweepResults {
        fingerprint: plan.fingerprint.clone(),
        seed: plan.seed,
        instances: counted.iter().sum::<u64>() as usize,
        diverged: diverged.iter().sum::<u64>() as usize,
        random: plan.random.iter().map(|(n, _)| n.clone()).collect(),
        groups,
        spacing_study: spacing_studies(plan, cells),
        step_error: sweep_step_error(plan),
        warnings: buckling.warnings.clone(),
        buckling,
    })
}

/// The step error the sweep's rods carry: the study's bounds where every grid point's rod and
/// every drawn parameter's range are like the study's, else the first reason they are not.
fn sweep_step_error(plan: &SweepPlan) -> StepError {
    let drawn: Vec<(&str, [f64; 2])> = plan
        .random
        .iter()
        .map(|(name, d)| (name.as_str(), [d.quantile(0.0), d.quantile(1.0)]))
        .collect();
    plan.groups
        .iter()
        .map(|g| step_error_drawn(&g.params, &drawn))
        .find(|e| matches!(e, StepError::DoesNotApply { .. }))
        .unwrap_or_else(|| step_error_drawn(&plan.base, &drawn))
}

/// One study per combination of every grid axis other than `stabilizer_spacing_m` (hardness
/// included), in the groups' order of first appearance; `cells` holds one cell per group.
fn spacing_studies(plan: &SweepPlan, cells: Vec<SpacingCell>) -> Vec<SpacingStudy> {
    let sp = &plan.spacing;
    let mut keys: Vec<Vec<(String, Option<f64>)>> = vec![];
    let mut members: Vec<Vec<SpacingCell>> = vec![];
    let mut hardness = vec![];
    for (g, (group, cell)) in plan.groups.iter().zip(cells).enumerate() {
        // An explicit layout is not a level of a uniform spacing: it has no place in the study.
        if group.params.stabilizer_positions_m.is_some() {
            continue;
        }
        let key: Vec<(String, Option<f64>)> = group
            .values
            .iter()
            .filter(|(k, _)| k != "stabilizer_spacing_m")
            .cloned()
            .collect();
        match keys.iter().position(|k| *k == key) {
            Some(i) => members[i].push(cell),
            None => {
                keys.push(key);
                members.push(vec![cell]);
                hardness.push(plan.group_hardness(g));
            }
        }
    }
    keys.into_iter()
        .zip(members)
        .zip(hardness)
        .map(|((key, cells), hardness_f)| {
            let grid = key.into_iter().collect();
            study(
                hardness_f,
                grid,
                cells,
                sp.radius_limit_mm,
                sp.target_probability,
                sp.jump_mm,
                &plan.base.measure_points_m,
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(text: &str) -> SweepPlan {
        SweepPlan::new(crate::sweep::schema::parse(text, "test").unwrap()).unwrap()
    }

    /// A sweep carries the study's bounds only where every grid point and every drawn range is
    /// like the study's rods.
    #[test]
    fn a_sweep_carries_the_step_error_only_where_the_study_speaks_for_it() {
        let applies = |text: &str| {
            sweep_step_error(&plan(text))
                .bound("max_radius_mm")
                .is_some()
        };
        let clearance = "[random.clearance_m]\ndist = \"uniform\"\nlow = 0.045\nhigh = 0.055\n";
        assert!(applies(&format!(
            "[sweep]\ninstances = 2\n{clearance}[grid]\nhardness_f = [4.65, 2.7]\n"
        )));
        assert!(!applies(&format!(
            "[sweep]\ninstances = 2\n{clearance}[grid]\nhardness_f = [4.65, 1.5]\n"
        )));
        assert!(!applies(
            "[sweep]\ninstances = 2\n[random.wall_stiffness_per_hardness_n_per_m]\ndist = \"uniform\"\nlow = 2e6\nhigh = 8e6\n"
        ));
        assert!(!applies(
            "[sweep]\ninstances = 2\n[random.hardness_f]\ndist = \"normal\"\nmean = 3.7\nstd = 0.3\n"
        ));
        assert!(!applies(
            "[sweep]\ninstances = 2\n[overrides]\ncells = 20\n"
        ));
    }
}
