//! A sweep's outputs from its instance table: `results.json` (per group statistics and the
//! spacing study), `instances.csv` on request, the SVG plots; and the merge of shards' tables.

use std::path::Path;

use serde_json::Value;

use crate::analysis::ensemble::{analyse_table, SweepResults};
use crate::analysis::source::{read_records, FileSource, TableSource};
use crate::error::{Error, Result};
use crate::report::manifest::{Manifest, MANIFEST, PART};
use crate::report::parquet::{TableReader, TableWriter, ROWS_PER_GROUP};
use crate::report::table::InstanceTable;
use crate::report::{atomic, plot};
use crate::sweep::plan::SweepPlan;
use crate::sweep::run::InstanceRecord;

/// How many instances of the table diverged, and a one-line account of them (per group, and
/// the first).
pub fn diverged_report(plan: &SweepPlan, source: &dyn TableSource) -> Result<Option<String>> {
    let table = source.table();
    let at = table
        .position("diverged_at_s")
        .expect("the divergence column");
    let drawn: Vec<usize> = plan
        .random
        .iter()
        .map(|(n, _)| table.position(n).expect("a drawn column"))
        .collect();
    let mut wanted = drawn.clone();
    wanted.push(at);
    let mut per_group = std::collections::BTreeMap::<usize, usize>::new();
    let (mut rows_seen, mut first) = (0usize, None);
    source.scan(&wanted, &mut |rows| {
        let (index, group, div) = (
            rows.indices(),
            rows.columns[1].ints(),
            rows.columns[at].reals(),
        );
        for i in 0..rows.len() {
            if let Some(t) = div[i] {
                *per_group.entry(group[i] as usize).or_default() += 1;
                if first.is_none() {
                    let d: Vec<f64> = drawn
                        .iter()
                        .map(|&c| rows.columns[c].reals()[i].unwrap_or(f64::NAN))
                        .collect();
                    first = Some((index[i] as u32, d, t));
                }
            }
        }
        rows_seen += rows.len();
        Ok(())
    })?;
    let Some((index, drawn, t)) = first else {
        return Ok(None);
    };
    let groups: Vec<String> = per_group
        .iter()
        .map(|(g, n)| format!("{n} in group {g} ({})", plan.groups[*g].label()))
        .collect();
    Ok(Some(format!(
        "{} of {rows_seen} instances diverged: {}; the first, instance {index} ({}), at t = {t:.4} s",
        per_group.values().sum::<usize>(),
        groups.join(", "),
        plan.describe(index, &drawn),
    )))
}

/// `instances.csv` from the table, row group by row group.
pub fn write_instances_csv(path: &Path, source: &FileSource) -> Result<()> {
    let (pending, file) = atomic::Pending::begin(path)?;
    let tmp = pending.tmp.clone();
    let err = |e: csv::Error| Error::file(tmp.display(), e);
    let mut w = csv::Writer::from_writer(std::io::BufWriter::new(file));
    let columns = source.table().columns();
    w.write_record(columns.iter().map(|(name, _)| name))
        .map_err(err)?;
    let reader = source.reader();
    for g in 0..reader.row_groups() {
        let rows = reader.read(g, None)?;
        for i in 0..rows.len() {
            w.write_record(rows.columns.iter().map(|c| c.csv(i)))
                .map_err(err)?;
        }
    }
    let inner = w.into_inner().map_err(|e| Error::file(tmp.display(), e))?;
    let file = inner
        .into_inner()
        .map_err(|e| Error::file(tmp.display(), e.error()))?;
    file.sync_all().map_err(|e| Error::file(tmp.display(), e))?;
    pending.commit()
}

/// `instances.parquet` from records in memory (a stopping sweep's, which holds them).
pub fn write_table(dir: &Path, plan: &SweepPlan, records: &[InstanceRecord]) -> Result<()> {
    let table = InstanceTable::new(plan);
    let mut w = TableWriter::create(&dir.join(PART), &table)?;
    for chunk in records.chunks(ROWS_PER_GROUP as usize) {
        w.append(table.rows(chunk))?;
    }
    w.finish()
}

/// The histogram of each healthy rod's peak axial velocity (its largest over the points), in
/// two passes over the table: the range, then the counts.
fn peak_velocity_histogram(
    plan: &SweepPlan,
    source: &dyn TableSource,
    bins: usize,
) -> Result<plot::Binned> {
    let table = source.table();
    let cols: Vec<usize> = (0..plan.base.measure_points_m.len())
        .map(|k| table.point_column(k, "peak_axial_velocity_mm_s"))
        .collect();
    let each = |visit: &mut dyn FnMut(f64)| {
        source.scan(&cols, &mut |rows| {
            for i in 0..rows.len() {
                let mut peak = None;
                for &c in &cols {
                    if let Some(v) = rows.columns[c].reals()[i] {
                        peak = Some(peak.map_or(v, |p: f64| p.max(v)).max(0.0));
                    }
                }
                if let Some(p) = peak {
                    visit(p);
                }
            }
            Ok(())
        })
    };
    let (mut lo, mut hi, mut n) = (f64::MAX, f64::MIN, 0u64);
    each(&mut |v| {
        lo = lo.min(v);
        hi = hi.max(v);
        n += 1;
    })?;
    let mut binned = plot::Binned::new(if n == 0 { None } else { Some((lo, hi)) }, bins);
    each(&mut |v| binned.add(v))?;
    Ok(binned)
}

/// All outputs of a complete run from its `instances.parquet` in `dir` (`instances.csv` with
/// `csv`, `sensitivity.*` with `[sensitivity]`, `report.html` with what `info` says ran);
/// `results.json` last, so it means "complete".
pub fn write_complete(
    dir: &Path,
    plan: &SweepPlan,
    csv: bool,
    info: &crate::report::pages::RunInfo,
) -> Result<Complete> {
    let source = FileSource::open(plan, &dir.join(PART))?;
    if csv {
        write_instances_csv(&dir.join("instances.csv"), &source)?;
    }
    let sensitivity = match plan.sensitivity {
        // The design's rods, bounded by its size (at most 65 536 base rows).
        Some(_) => {
            let records = read_records(&source)?;
            crate::report::sensitivity::sensitivity_json(plan, &records)
        }
        None => None,
    };
    if let Some(s) = &sensitivity {
        crate::report::sensitivity::write(dir, s)?;
    }
    let results = analyse_table(plan, &source)?;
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
    plot::histogram(
        &dir.join("peak_axial_velocity.svg"),
        "peak axial vibration velocity",
        "mm/s",
        &peak_velocity_histogram(plan, &source, 30)?,
    )?;
    // Through a Value: its keys are sorted, as results.json has always had them.
    let mut value = serde_json::to_value(&results).expect("results serialise");
    if let (Some(mark), Some(obj)) = (coarse_mark(plan), value.as_object_mut()) {
        obj.insert("coarse_dt".into(), mark);
    }
    let page = crate::report::pages::sweep(dir, plan, &results, sensitivity.as_ref(), info)?;
    crate::report::html::write(dir, &page)?;
    atomic::write_json(&dir.join("results.json"), &value)?;
    Ok(Complete {
        results,
        sensitivity,
    })
}

/// With `[sweep] allow_coarse_dt`, the mark `results.json` carries: that rods above their
/// step limit were run, and the grid points whose own parameters are above it.
fn coarse_mark(plan: &SweepPlan) -> Option<Value> {
    if !plan.file.sweep.allow_coarse_dt {
        return None;
    }
    let above: Vec<usize> = plan
        .groups
        .iter()
        .enumerate()
        .filter(|(_, g)| g.params.dt_s > crate::model::limits::step_limit(&g.params).dt_max_s)
        .map(|(k, _)| k)
        .collect();
    Some(serde_json::json!({
        "allowed": true,
        "groups_above_step_limit": above,
        "note": "allow_coarse_dt: rods whose step is above their step limit were run anyway; their results are not converged in the step",
    }))
}

/// What a complete run wrote, for the console.
pub struct Complete {
    pub results: SweepResults,
    /// `sensitivity.json`, with `[sensitivity]`.
    pub sensitivity: Option<Value>,
}

/// Reads shard folders, checks each manifest and part (checksum, fingerprint, every field),
/// that they belong to one sweep and cover it, then streams the parts in index order into
/// `out/instances.parquet`, checking every row's index and group: returns the sweep.
pub fn merge_shards(dirs: &[std::path::PathBuf], out: &Path) -> Result<SweepPlan> {
    let dirs_given = dirs.len();
    let mut shards: Vec<(Manifest, &std::path::PathBuf)> = vec![];
    let mut plan = None;
    for d in dirs {
        // A shard that failed or is still running has a folder but no manifest (it is written
        // last, atomically): it counts as missing, named below by its index.
        if !d.join(MANIFEST).exists() && d.is_dir() {
            eprintln!(
                "{}: no {MANIFEST} (a failed or unfinished shard)",
                d.display()
            );
            continue;
        }
        let m = Manifest::read(d)?;
        let p = m.validate(d)?;
        plan.get_or_insert(p);
        shards.push((m, d));
    }
    let Some(plan) = plan else {
        return Err(Error::invalid(
            "merge",
            format!("{} folders", dirs_given),
            &format!("no finished shard among them (each needs a {MANIFEST})"),
        ));
    };
    let fp = plan.fingerprint.clone();
    for (m, d) in &shards {
        if m.fingerprint != fp {
            return Err(Error::invalid(
                "fingerprint",
                &m.fingerprint,
                &format!(
                    "{} is from a different sweep file or seed (expected {fp})",
                    d.display()
                ),
            ));
        }
    }
    let count = shards[0].0.shard.count;
    let mut have = vec![false; count as usize];
    for (m, d) in &shards {
        if m.shard.count != count {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", m.shard.index, m.shard.count),
                &format!(
                    "{} was cut into {} shards, the others into {count} (a shard left from another submission?)",
                    d.display(),
                    m.shard.count
                ),
            ));
        }
        if std::mem::replace(&mut have[m.shard.index as usize], true) {
            return Err(Error::invalid(
                "shard",
                format!("{}/{count}", m.shard.index),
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
    shards.sort_by_key(|(m, _)| m.shard.index);
    let table = InstanceTable::new(&plan);
    let mut w = TableWriter::create(&out.join(PART), &table)?;
    for (m, d) in &shards {
        let path = d.join(PART);
        let reader = TableReader::open(&path, &table)?;
        let refuse = |why: String| Error::file(path.display(), format!("refused: {why}"));
        if reader.num_rows() != m.rows {
            return Err(refuse(format!(
                "{} rows where its manifest says {}",
                reader.num_rows(),
                m.rows
            )));
        }
        let mut next = m.first as i64;
        for g in 0..reader.row_groups() {
            let rows = reader.read(g, None)?;
            for (&index, &group) in rows.indices().iter().zip(rows.columns[1].ints()) {
                if index != next {
                    return Err(refuse(format!(
                        "row of instance {index} where {next} belongs"
                    )));
                }
                if group != plan.group_of(index as u32) as i64 {
                    return Err(refuse(format!(
                        "instance {index}: group = {group} (it is {})",
                        plan.group_of(index as u32)
                    )));
                }
                next += 1;
            }
            w.append(rows)?;
        }
        crate::memory::release_freed_memory();
    }
    w.finish()?;
    crate::memory::release_freed_memory();
    Ok(plan)
}
