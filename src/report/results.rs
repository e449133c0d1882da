//! A sweep's outputs: `results.json` (per group statistics and the spacing study), `shard.json`
//! (the per-instance table that merges exactly), `instances.csv` and the SVG plots.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::analysis::ensemble::{analyse, SweepResults};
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

/// `instances.csv`: the instance table (`report::table`), one row per instance.
pub fn write_instances_csv(
    path: &Path,
    plan: &SweepPlan,
    records: &[InstanceRecord],
) -> Result<()> {
    let table = crate::report::table::InstanceTable::new(plan);
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| Error::file(path.display(), e);
    w.write_record(table.columns().iter().map(|(name, _)| name))
        .map_err(err)?;
    for r in records {
        w.write_record(table.row(r).iter().map(|c| c.csv()))
            .map_err(err)?;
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
    crate::report::parquet::write_instances_parquet(&dir.join("instances.parquet"), plan, records)?;
    let sensitivity = crate::report::sensitivity::sensitivity_json(plan, records);
    if let Some(s) = &sensitivity {
        crate::report::sensitivity::write(dir, s)?;
    }
    let results = analyse(plan, records);
    for (g, group) in results.groups.iter().enumerate() {
        let r = &group.max_radius_mm;
        let fit = crate::analysis::fit::exponential_fit(&plan.base.measure_points_m, &r.mean);
        plot::radius_depth(
            &dir.join(format!("radius_depth_group{g}.svg")),
            &plan.groups[g].label(),
            &plan.base.measure_points_m,
            ("ensemble mean of the max radius (mm)", &r.mean),
            Some((&r.p5, &r.p95)),
            fit.as_ref(),
        )?;
    }
    let series: Vec<plot::ExceedanceSeries> = results
        .spacing_study
        .iter()
        .map(|s| plot::ExceedanceSeries {
            label: s.label(),
            levels: s
                .spacings_m
                .iter()
                .zip(&s.exceedance_probability)
                .zip(&s.exceedance_ci95)
                .map(|((v, &p), &ci)| (v.as_f64(), p, ci))
                .collect(),
        })
        .collect();
    plot::exceedance(
        &dir.join("exceedance.svg"),
        "exceedance probability by stabilizer spacing",
        plan.spacing.radius_limit_mm,
        Some(plan.spacing.target_probability),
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
    // Through a Value: its keys are sorted, as results.json has always had them.
    let value = serde_json::to_value(&results).expect("results serialise");
    atomic::write_json(&dir.join("results.json"), &value)?;
    Ok(Complete {
        results,
        sensitivity,
    })
}

/// What a complete run wrote, for the console.
pub struct Complete {
    pub results: SweepResults,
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
