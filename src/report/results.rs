//! A sweep's outputs: `results.json` (per group statistics and the spacing study), `shard.json`
//! (the per-instance table that merges exactly), `instances.csv` and the SVG plots.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::analysis::fit::exponential_fit;
use crate::analysis::spacing::{study, SpacingCell, SpacingStudy};
use crate::analysis::stats::{summarise, Summary};
use crate::error::{Error, Result};
use crate::report::{atomic, plot};
use crate::sweep::plan::{Shard, SweepPlan};
use crate::sweep::run::InstanceRecord;

/// What one shard (or a whole run) leaves behind to be merged.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShardFile {
    pub fingerprint: String,
    /// The sweep file itself, so a merge rebuilds the plan without it.
    pub sweep: crate::sweep::schema::SweepFile,
    pub shard: Shard,
    pub total_instances: u32,
    pub first: u32,
    pub end: u32,
    pub records: Vec<InstanceRecord>,
    /// SHA-256 of this file's content with this field empty: an edited or truncated shard
    /// is refused by `auger merge`.
    #[serde(default)]
    pub checksum: String,
}

impl ShardFile {
    /// The checksum of everything but the checksum itself: the compact JSON with the field
    /// empty, streamed into the hash (no copy of the records, no text of them in memory).
    pub fn content_checksum(&mut self) -> String {
        use sha2::Digest;
        /// `io::Write` into the hash.
        struct Hashing(sha2::Sha256);
        impl std::io::Write for Hashing {
            fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
                self.0.update(bytes);
                Ok(bytes.len())
            }
            fn flush(&mut self) -> std::io::Result<()> {
                Ok(())
            }
        }
        let kept = std::mem::take(&mut self.checksum);
        let mut hashing = Hashing(sha2::Sha256::new());
        serde_json::to_writer(&mut hashing, &*self).expect("shard serialises");
        self.checksum = kept;
        hashing
            .0
            .finalize()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// Sets the checksum; call last before writing.
    pub fn seal(mut self) -> Self {
        self.checksum = self.content_checksum();
        self
    }

    /// Every field checked against the sweep it names; the error names the problem.
    fn validate(&mut self) -> std::result::Result<SweepPlan, String> {
        let content = self.content_checksum();
        if self.checksum != content {
            return Err("its content changed after it was written (checksum mismatch)".into());
        }
        let plan = SweepPlan::new(self.sweep.clone()).map_err(|e| format!("its sweep: {e}"))?;
        if plan.fingerprint != self.fingerprint {
            return Err(format!(
                "its fingerprint {} is not its sweep's {}",
                self.fingerprint, plan.fingerprint
            ));
        }
        let total = plan.total_instances();
        if self.total_instances != total {
            return Err(format!(
                "total_instances = {} but its sweep has {total}",
                self.total_instances
            ));
        }
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return Err(format!(
                "shard = {}/{} is not i/n with i < n",
                self.shard.index, self.shard.count
            ));
        }
        let range = self.shard.range(total);
        if (self.first, self.end) != (range.start, range.end) {
            return Err(format!(
                "instances {}..{} but shard {}/{} holds {}..{}",
                self.first, self.end, self.shard.index, self.shard.count, range.start, range.end
            ));
        }
        if self.records.len() != range.len() {
            return Err(format!(
                "{} records for {} instances",
                self.records.len(),
                range.len()
            ));
        }
        let points = plan.base.measure_points_m.len();
        for (r, index) in self.records.iter().zip(range) {
            let bad = if r.index != index {
                Some(format!("record index {} where {index} belongs", r.index))
            } else if r.group != plan.group_of(index) {
                Some(format!(
                    "group = {} (it is {})",
                    r.group,
                    plan.group_of(index)
                ))
            } else if r.drawn.len() != plan.random.len() {
                Some(format!("{} drawn values", r.drawn.len()))
            } else if r.observables.points.len() != points {
                Some(format!("{} measure points", r.observables.points.len()))
            } else {
                None
            };
            if let Some(why) = bad {
                return Err(format!("instance {index}: {why}"));
            }
        }
        Ok(plan)
    }
}

fn per_point(s: &[Summary]) -> Value {
    let f = |g: &dyn Fn(&Summary) -> f64| s.iter().map(g).collect::<Vec<f64>>();
    json!({
        "mean": f(&|x| x.mean), "std": f(&|x| x.std), "p5": f(&|x| x.p5), "p50": f(&|x| x.p50),
        "p95": f(&|x| x.p95), "mean_se": f(&|x| x.mean_se), "p5_se": f(&|x| x.p5_se),
        "p50_se": f(&|x| x.p50_se), "p95_se": f(&|x| x.p95_se),
    })
}

/// What one complete table gives, computed once: `results.json` and the spacing studies in it.
pub struct Analysis {
    pub results: Value,
    pub studies: Vec<SpacingStudy>,
}

/// The per-group statistics and the spacing studies of the complete per-instance table (sorted
/// by index). Diverged instances are counted per group (`diverged`) and left out of every
/// statistic and fit; the spacing study counts them as exceeding.
pub fn analyse(plan: &SweepPlan, records: &[InstanceRecord]) -> Analysis {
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
        let col = |k: usize, f: &dyn Fn(&crate::observe::PointObservables) -> f64| -> Vec<f64> {
            rec.iter().map(|r| f(&r.observables.points[k])).collect()
        };
        let per = |f: &dyn Fn(&crate::observe::PointObservables) -> f64| -> Vec<Summary> {
            (0..points.len()).map(|k| summarise(&col(k, f))).collect()
        };
        let radius = per(&|o| o.max_radius_mm);
        let velocity = per(&|o| o.peak_axial_velocity_mm_s);
        let contact = per(&|o| o.contact_fraction);
        let impacts = per(&|o| o.impacts);
        // Ensemble fit over every (instance, point) pair.
        let (mut d, mut r) = (vec![], vec![]);
        for rr in &rec {
            for (k, y) in points.iter().enumerate() {
                d.push(*y);
                r.push(rr.observables.points[k].max_radius_mm);
            }
        }
        let fit = exponential_fit(&d, &r);
        let any: Vec<f64> = rec
            .iter()
            .map(|r| r.observables.max_radius_any_mm)
            .collect();
        // A diverged rod counts as exceeding: the conservative choice (only reached with
        // allow_diverged; otherwise no results are written).
        let exceeding = all
            .iter()
            .filter(|r| r.observables.diverged() || r.observables.max_radius_any_mm > limit)
            .count() as u64;
        cells.push(SpacingCell {
            spacing_m: group.params.stabilizer_spacing_m,
            exceeding,
            counted: all.len() as u64,
            // NaN (null) where every rod diverged: the jump rule then finds no jump.
            mean_max_radius_mm: radius.iter().map(|s| s.mean).collect(),
        });
        groups.push(json!({
            // Null where the rods draw their own (instances.csv has each one's).
            "hardness_f": plan.group_hardness(g),
            "spacing_m": group.params.stabilizer_spacing_m,
            "grid": group.values.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "instances": all.len(),
            "diverged": all.len() - rec.len(),
            "measure_points_m": points,
            "max_radius_mm": per_point(&radius),
            "peak_axial_velocity_mm_s": per_point(&velocity),
            "contact_fraction": per_point(&contact),
            "impacts": per_point(&impacts),
            "max_radius_any_mm": per_point(&[summarise(&any)]),
            "fit": fit.map(|f| json!({"a_mm": f.a_mm, "b_per_m": f.b_per_m, "b_ci95": f.b_ci95, "r2": f.r2})),
        }));
    }
    let studies = spacing_studies_of(plan, cells);
    let results = json!({
        "fingerprint": plan.fingerprint,
        "seed": plan.seed,
        "instances": records.len(),
        "diverged": records.iter().filter(|r| r.observables.diverged()).count(),
        "random": plan.random.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "groups": groups,
        "spacing_study": studies,
    });
    Analysis { results, studies }
}

/// `results.json` of the complete per-instance table (see `analyse`).
pub fn results_json(plan: &SweepPlan, records: &[InstanceRecord]) -> Value {
    analyse(plan, records).results
}

/// The spacing studies of the complete per-instance table (see `analyse`).
pub fn spacing_studies(plan: &SweepPlan, records: &[InstanceRecord]) -> Vec<SpacingStudy> {
    analyse(plan, records).studies
}

/// One study per combination of every grid axis other than `stabilizer_spacing_m` (hardness
/// included), in the groups' order of first appearance; `cells` holds one cell per group.
fn spacing_studies_of(plan: &SweepPlan, cells: Vec<SpacingCell>) -> Vec<SpacingStudy> {
    let sp = &plan.spacing;
    let mut keys: Vec<Vec<(String, Option<f64>)>> = vec![];
    let mut members: Vec<Vec<SpacingCell>> = vec![];
    let mut hardness = vec![];
    for (group_index, (group, cell)) in plan.groups.iter().zip(cells).enumerate() {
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
                hardness.push(plan.group_hardness(group_index));
            }
        }
    }
    keys.into_iter()
        .zip(members)
        .zip(hardness)
        .map(|((key, cells), hardness_f)| {
            let grid = key
                .into_iter()
                .map(|(k, v)| (k, json!(v)))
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

/// How many of `records` diverged, and a one-line account of them (per group, and the first).
pub fn diverged_report(plan: &SweepPlan, records: &[InstanceRecord]) -> Option<String> {
    let bad: Vec<&InstanceRecord> = records
        .iter()
        .filter(|r| r.observables.diverged())
        .collect();
    let first = bad.first()?;
    let mut per_group = std::collections::BTreeMap::<usize, usize>::new();
    for r in &bad {
        *per_group.entry(r.group).or_default() += 1;
    }
    let groups: Vec<String> = per_group
        .iter()
        .map(|(g, n)| format!("{n} in group {g} ({})", plan.groups[*g].label()))
        .collect();
    Some(format!(
        "{} of {} instances diverged: {}; the first, instance {} ({}), at t = {:.4} s",
        bad.len(),
        records.len(),
        groups.join(", "),
        first.index,
        plan.describe(first.index, &first.drawn),
        first.observables.diverged_at_s.unwrap_or(f64::NAN)
    ))
}

pub fn write_instances_csv(
    path: &Path,
    plan: &SweepPlan,
    records: &[InstanceRecord],
) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    // A drawn hardness is in its own column among the draws; the group's would be the preset's.
    let group_hardness = !plan.is_drawn("hardness_f");
    let mut header = vec!["index".to_string(), "group".into()];
    if group_hardness {
        header.push("hardness_f".into());
    }
    header.push("spacing_m".into());
    header.extend(plan.random.iter().map(|(n, _)| n.clone()));
    for k in 1..=plan.base.measure_points_m.len() {
        header.push(format!("p{k}_max_radius_mm"));
        header.push(format!("p{k}_peak_axial_velocity_mm_s"));
        header.push(format!("p{k}_contact_fraction"));
    }
    header.extend([
        "max_radius_any_mm".into(),
        "max_penetration_mm".into(),
        "bit_speed_fluctuation".into(),
        "diverged_at_s".into(),
    ]);
    let err = |e: csv::Error| Error::file(path.display(), e);
    w.write_record(&header).map_err(err)?;
    for r in records {
        let gp = &plan.groups[r.group].params;
        let mut row = vec![r.index.to_string(), r.group.to_string()];
        if group_hardness {
            row.push(gp.hardness_f.to_string());
        }
        row.push(
            gp.stabilizer_spacing_m
                .map_or("none".into(), |s| s.to_string()),
        );
        row.extend(r.drawn.iter().map(|v| v.to_string()));
        let o = &r.observables;
        // A diverged instance has no observables: empty cells, never numbers that look real.
        let cell = |v: f64| {
            if o.diverged() {
                String::new()
            } else {
                v.to_string()
            }
        };
        for p in &o.points {
            row.push(cell(p.max_radius_mm));
            row.push(cell(p.peak_axial_velocity_mm_s));
            row.push(cell(p.contact_fraction));
        }
        row.extend(
            [
                o.max_radius_any_mm,
                o.max_penetration_mm,
                o.bit_speed_fluctuation,
            ]
            .map(cell),
        );
        row.push(o.diverged_at_s.map_or(String::new(), |t| t.to_string()));
        w.write_record(&row).map_err(err)?;
    }
    atomic::write(
        path,
        &w.into_inner().map_err(|e| Error::file(path.display(), e))?,
    )
}

/// All outputs of a complete set of records (`sensitivity.*` too, with `[sensitivity]`); `results.json` last, so it means "complete".
pub fn write_complete(
    dir: &Path,
    plan: &SweepPlan,
    records: &[InstanceRecord],
) -> Result<Complete> {
    write_instances_csv(&dir.join("instances.csv"), plan, records)?;
    let sensitivity = crate::report::sensitivity::sensitivity_json(plan, records);
    if let Some(s) = &sensitivity {
        crate::report::sensitivity::write(dir, s)?;
    }
    let Analysis { results, studies } = analyse(plan, records);
    for (g, group) in results["groups"]
        .as_array()
        .expect("results_json writes groups")
        .iter()
        .enumerate()
    {
        let mean: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["mean"].clone()).unwrap_or_default();
        let p5: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["p5"].clone()).unwrap_or_default();
        let p95: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["p95"].clone()).unwrap_or_default();
        let fit = crate::analysis::fit::exponential_fit(&plan.base.measure_points_m, &mean);
        plot::radius_depth(
            &dir.join(format!("radius_depth_group{g}.svg")),
            &plan.groups[g].label(),
            &plan.base.measure_points_m,
            ("ensemble mean of the max radius (mm)", &mean),
            Some((&p5, &p95)),
            fit.as_ref(),
        )?;
    }
    let series: Vec<plot::ExceedanceSeries> = studies
        .iter()
        .map(|s| {
            let other: Vec<String> = s
                .grid
                .iter()
                .filter(|(k, _)| k.as_str() != "hardness_f")
                .map(|(k, v)| format!("{k} = {v}"))
                .collect();
            let f = s
                .hardness_f
                .map_or("f drawn per rod".into(), |f| format!("f = {f}"));
            let label = if other.is_empty() {
                f
            } else {
                format!("{f}, {}", other.join(", "))
            };
            let levels = s
                .spacings_m
                .iter()
                .zip(&s.exceedance_probability)
                .zip(&s.exceedance_ci95)
                .map(|((v, &p), &ci)| (v.as_f64(), p, ci))
                .collect();
            plot::ExceedanceSeries { label, levels }
        })
        .collect();
    plot::exceedance(
        &dir.join("exceedance.svg"),
        "exceedance probability by stabilizer spacing",
        plan.spacing.radius_limit_mm,
        &series,
    )?;
    let peaks: Vec<f64> = records
        .iter()
        .map(|r| {
            r.observables
                .points
                .iter()
                .map(|p| p.peak_axial_velocity_mm_s)
                .fold(0.0, f64::max)
        })
        .collect();
    plot::histogram(
        &dir.join("peak_axial_velocity.svg"),
        "peak axial vibration velocity",
        "mm/s",
        &peaks,
        30,
    )?;
    atomic::write_json(&dir.join("results.json"), &results)?;
    Ok(Complete {
        results,
        sensitivity,
    })
}

/// What a complete run wrote, for the console.
pub struct Complete {
    pub results: Value,
    /// `sensitivity.json`, with `[sensitivity]`.
    pub sensitivity: Option<Value>,
}

/// Reads shard folders, checks each shard (checksum, fingerprint, every field) and that they
/// belong to one sweep and cover it, and returns the records.
pub fn merge_shards(
    plan_fingerprint: Option<&str>,
    dirs: &[std::path::PathBuf],
) -> Result<(crate::sweep::schema::SweepFile, Vec<InstanceRecord>)> {
    let dirs_given = dirs.len();
    let mut shards: Vec<ShardFile> = vec![];
    let mut read_dirs = vec![];
    for d in dirs {
        let path = d.join("shard.json");
        // A shard that failed or is still running has a folder but no shard.json (it is
        // written last, atomically): it counts as missing, named below by its index.
        if !path.exists() && d.is_dir() {
            eprintln!(
                "{}: no shard.json (a failed or unfinished shard)",
                d.display()
            );
            continue;
        }
        let text = std::fs::read_to_string(&path).map_err(|e| Error::file(path.display(), e))?;
        let mut s: ShardFile =
            serde_json::from_str(&text).map_err(|e| Error::file(path.display(), e))?;
        drop(text);
        s.validate()
            .map_err(|why| Error::file(path.display(), format!("refused: {why}")))?;
        shards.push(s);
        read_dirs.push(d);
    }
    let dirs = read_dirs;
    let Some(first) = shards.first() else {
        return Err(Error::invalid(
            "merge",
            format!("{} folders", dirs_given),
            "no finished shard among them (each needs a shard.json)",
        ));
    };
    let fp = plan_fingerprint.unwrap_or(&first.fingerprint).to_string();
    let sweep = first.sweep.clone();
    for (s, d) in shards.iter().zip(&dirs) {
        if s.fingerprint != fp {
            return Err(Error::invalid(
                "fingerprint",
                &s.fingerprint,
                &format!(
                    "{} is from a different sweep file or seed (expected {fp})",
                    d.display()
                ),
            ));
        }
    }
    let count = first.shard.count;
    let total = first.total_instances;
    let mut have = vec![false; count as usize];
    for (s, d) in shards.iter().zip(&dirs) {
        if s.shard.count != count {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", s.shard.index, s.shard.count),
                &format!(
                    "{} was cut into {} shards, the others into {count} (a shard left from another submission?)",
                    d.display(),
                    s.shard.count
                ),
            ));
        }
        if std::mem::replace(&mut have[s.shard.index as usize], true) {
            return Err(Error::invalid(
                "shard",
                format!("{}/{count}", s.shard.index),
                &format!("given twice ({})", d.display()),
            ));
        }
    }
    let missing: Vec<String> = (0..count)
        .filter(|&i| !have[i as usize])
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(Error::invalid(
            "shards",
            format!("{}/{count}", missing.join(",")),
            "missing: rerun these shards, then merge again",
        ));
    }
    let mut records: Vec<InstanceRecord> = shards.into_iter().flat_map(|s| s.records).collect();
    records.sort_by_key(|r| r.index);
    debug_assert_eq!(records.len() as u32, total);
    Ok((sweep, records))
}
