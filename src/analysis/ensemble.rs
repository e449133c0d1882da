//! A sweep's ensemble results, typed: per group the statistics of every observable and the
//! ensemble fit, and the spacing studies. `SweepResults` is the schema of `results.json`: it
//! is written from these fields and read back into them, never through string keys.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::fit::{exponential_fit, ExpFit};
use crate::analysis::spacing::{study, SpacingCell, SpacingStudy};
use crate::analysis::stats::{summarise, Summary};
use crate::observe::PointObservables;
use crate::sweep::plan::SweepPlan;
use crate::sweep::run::InstanceRecord;

/// serde for `Vec<f64>` whose NaNs (a statistic of no rods) are written as null: null reads
/// back as NaN, so a written file parses into the struct it came from.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        let opt: Vec<Option<f64>> = v.iter().map(|x| x.is_finite().then_some(*x)).collect();
        opt.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let opt = Vec::<Option<f64>>::deserialize(d)?;
        Ok(opt.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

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
}

/// The statistics of the complete per-instance table. Diverged instances are left out of every
/// statistic and fit; the spacing study counts them as exceeding.
pub fn analyse(plan: &SweepPlan, records: &[InstanceRecord]) -> SweepResults {
    let points = &plan.base.measure_points_m;
    let limit = plan.spacing.radius_limit_mm;
    let mut by_group: Vec<Vec<&InstanceRecord>> = vec![vec![]; plan.groups.len()];
    for r in records {
        by_group[r.group].push(r);
    }
    let mut groups = vec![];
    let mut cells = vec![];
    for (g, (group, all)) in plan.groups.iter().zip(&by_group).enumerate() {
        let rec: Vec<&InstanceRecord> = all
            .iter()
            .copied()
            .filter(|r| !r.observables.diverged())
            .collect();
        let per = |f: fn(&PointObservables) -> f64| -> Vec<Summary> {
            (0..points.len())
                .map(|k| {
                    let column: Vec<f64> =
                        rec.iter().map(|r| f(&r.observables.points[k])).collect();
                    summarise(&column)
                })
                .collect()
        };
        let radius = per(|o| o.max_radius_mm);
        let (mut d, mut r) = (vec![], vec![]);
        for rr in &rec {
            for (k, y) in points.iter().enumerate() {
                d.push(*y);
                r.push(rr.observables.points[k].max_radius_mm);
            }
        }
        let any: Vec<f64> = rec
            .iter()
            .map(|r| r.observables.max_radius_any_mm)
            .collect();
        // A diverged rod counts as exceeding: the conservative choice (only reached with
        // allow_diverged; otherwise no results are written).
        let exceeding = all.iter().filter(|r| r.observables.exceeds(limit)).count() as u64;
        cells.push(SpacingCell {
            spacing_m: group.params.stabilizer_spacing_m,
            exceeding,
            counted: all.len() as u64,
            // NaN where every rod diverged: the jump rule then finds no jump.
            mean_max_radius_mm: radius.iter().map(|s| s.mean).collect(),
        });
        groups.push(GroupResult {
            hardness_f: plan.group_hardness(g),
            spacing_m: group.params.stabilizer_spacing_m,
            stabilizer_positions_m: group.params.stabilizer_positions_m.clone(),
            grid: group.values.iter().cloned().collect(),
            instances: all.len(),
            diverged: all.len() - rec.len(),
            measure_points_m: points.clone(),
            max_radius_mm: PerPoint::of(&radius),
            peak_axial_velocity_mm_s: PerPoint::of(&per(|o| o.peak_axial_velocity_mm_s)),
            contact_fraction: PerPoint::of(&per(|o| o.contact_fraction)),
            impacts: PerPoint::of(&per(|o| o.impacts)),
            max_radius_any_mm: PerPoint::of(&[summarise(&any)]),
            fit: exponential_fit(&d, &r),
        });
    }
    SweepResults {
        fingerprint: plan.fingerprint.clone(),
        seed: plan.seed,
        instances: records.len(),
        diverged: records.iter().filter(|r| r.observables.diverged()).count(),
        random: plan.random.iter().map(|(n, _)| n.clone()).collect(),
        groups,
        spacing_study: spacing_studies(plan, cells),
    }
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
            let grid = key
                .into_iter()
                .map(|(k, v)| (k, serde_json::json!(v)))
                .collect::<serde_json::Map<_, _>>();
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
