//! A sweep's outputs from its instance table: `results.json` (per group statistics and the
//! spacing study), `instances.csv` on request, the SVG plots; and the merge of shards' tables.

use std::path::Path;

use serde_json::Value;

use crate::error::{Error, Result};
use crate::output::atomic;
use crate::report::plot;
use crate::sweep::plan::SweepPlan;
use crate::sweep::results::ensemble::{analyse_table, SweepResults};
use crate::sweep::table::manifest::PART;
use crate::sweep::table::parquet::{TableWriter, ROWS_PER_GROUP};
use crate::sweep::table::source::{read_records, FileSource, TableSource};
use crate::sweep::table::InstanceRecord;
use crate::sweep::table::InstanceTable;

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
            crate::sweep::results::sensitivity::SensitivityResults::of(plan, &records)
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
    pub sensitivity: Option<crate::sweep::results::sensitivity::SensitivityResults>,
}
