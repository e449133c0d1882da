//! A sweep's outputs: `results.json` (per group statistics and the spacing study), `shard.json`
//! (the per-instance table that merges exactly), `instances.csv` and the SVG plots.

use std::path::Path;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

use crate::analysis::fit::exponential_fit;
use crate::analysis::stats::{summarise, wilson95, Summary};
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
}

fn per_point(s: &[Summary]) -> Value {
    let f = |g: &dyn Fn(&Summary) -> f64| s.iter().map(g).collect::<Vec<f64>>();
    json!({
        "mean": f(&|x| x.mean), "std": f(&|x| x.std), "p5": f(&|x| x.p5), "p50": f(&|x| x.p50),
        "p95": f(&|x| x.p95), "mean_se": f(&|x| x.mean_se), "p5_se": f(&|x| x.p5_se),
        "p50_se": f(&|x| x.p50_se), "p95_se": f(&|x| x.p95_se),
    })
}

/// `results.json` from the complete per-instance table (sorted by index).
pub fn results_json(plan: &SweepPlan, records: &[InstanceRecord]) -> Value {
    let points = &plan.base.measure_points_m;
    let mut groups = vec![];
    let mut per_group_any: Vec<Vec<f64>> = vec![];
    let mut per_group_mean_r: Vec<Vec<f64>> = vec![];
    for (g, group) in plan.groups.iter().enumerate() {
        let rec: Vec<&InstanceRecord> = records.iter().filter(|r| r.group == g).collect();
        let col = |k: usize, f: &dyn Fn(&crate::observe::PointObservables) -> f64| -> Vec<f64> {
            rec.iter().map(|r| f(&r.observables.points[k])).collect()
        };
        let radius: Vec<Summary> = (0..points.len())
            .map(|k| summarise(&col(k, &|o| o.max_radius_mm)))
            .collect();
        let velocity: Vec<Summary> = (0..points.len())
            .map(|k| summarise(&col(k, &|o| o.peak_axial_velocity_mm_s)))
            .collect();
        let contact: Vec<Summary> = (0..points.len())
            .map(|k| summarise(&col(k, &|o| o.contact_fraction)))
            .collect();
        let impacts: Vec<Summary> = (0..points.len())
            .map(|k| summarise(&col(k, &|o| o.impacts)))
            .collect();
        // Ensemble fit over every (instance, point) pair.
        let (mut d, mut r) = (vec![], vec![]);
        for rr in &rec {
            for (k, y) in points.iter().enumerate() {
                d.push(*y);
                r.push(rr.observables.points[k].max_radius_mm);
            }
        }
        let fit = exponential_fit(&d, &r);
        per_group_any.push(
            rec.iter()
                .map(|r| r.observables.max_radius_any_mm)
                .collect(),
        );
        per_group_mean_r.push(radius.iter().map(|s| s.mean).collect());
        groups.push(json!({
            "hardness_f": group.params.hardness_f,
            "spacing_m": group.params.stabilizer_spacing_m,
            "grid": group.values.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
            "instances": rec.len(),
            "measure_points_m": points,
            "max_radius_mm": per_point(&radius),
            "peak_axial_velocity_mm_s": per_point(&velocity),
            "contact_fraction": per_point(&contact),
            "impacts": per_point(&impacts),
            "max_radius_any_mm": per_point(&[summarise(per_group_any.last().unwrap())]),
            "fit": fit.map(|f| json!({"a_mm": f.a_mm, "b_per_m": f.b_per_m, "b_ci95": f.b_ci95, "r2": f.r2})),
        }));
    }
    // Spacing study per hardness level.
    let mut hardness: Vec<f64> = plan.groups.iter().map(|g| g.params.hardness_f).collect();
    hardness.sort_by(|a, b| b.total_cmp(a));
    hardness.dedup();
    let sp = &plan.spacing;
    let mut study = vec![];
    for f in hardness {
        let mut rows: Vec<(Option<f64>, usize)> = (0..plan.groups.len())
            .filter(|&g| plan.groups[g].params.hardness_f == f)
            .map(|g| (plan.groups[g].params.stabilizer_spacing_m, g))
            .collect();
        // Ascending spacing, "none" (no stabilizers) as the widest.
        rows.sort_by(|a, b| {
            a.0.unwrap_or(f64::INFINITY)
                .total_cmp(&b.0.unwrap_or(f64::INFINITY))
        });
        let mut probs = vec![];
        let mut cis = vec![];
        let mut recommended: Option<Value> = None;
        for &(s, g) in &rows {
            let any = &per_group_any[g];
            let k = any.iter().filter(|&&r| r > sp.radius_limit_mm).count() as u64;
            let n = any.len() as u64;
            let ci = wilson95(k, n);
            let p_hat = k as f64 / n.max(1) as f64;
            probs.push(p_hat);
            cis.push(ci);
            if p_hat <= sp.target_probability {
                recommended = Some(json!(s));
            }
        }
        // The paper's rule on the widest group: the first point whose mean maximum radius
        // exceeds point 1's by the jump.
        let widest = rows.last().map(|r| r.1);
        let jump = widest.and_then(|g| {
            let m = &per_group_mean_r[g];
            (1..m.len())
                .find(|&k| m[k] - m[0] >= sp.jump_mm)
                .map(|k| plan.base.measure_points_m[k])
        });
        study.push(json!({
            "hardness_f": f,
            "spacings_m": rows.iter().map(|r| json!(r.0)).collect::<Vec<_>>(),
            "exceedance_probability": probs,
            "exceedance_ci95": cis,
            "radius_limit_mm": sp.radius_limit_mm,
            "target_probability": sp.target_probability,
            "recommended_spacing_m": recommended.unwrap_or(Value::Null),
            "jump_rule_spacing_m": jump,
        }));
    }
    json!({
        "fingerprint": plan.fingerprint,
        "seed": plan.seed,
        "instances": records.len(),
        "random": plan.random.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "groups": groups,
        "spacing_study": study,
    })
}

pub fn write_instances_csv(
    path: &Path,
    plan: &SweepPlan,
    records: &[InstanceRecord],
) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "index".to_string(),
        "group".into(),
        "hardness_f".into(),
        "spacing_m".into(),
    ];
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
    ]);
    let err = |e: csv::Error| Error::file(path.display(), e);
    w.write_record(&header).map_err(err)?;
    for r in records {
        let gp = &plan.groups[r.group].params;
        let mut row = vec![
            r.index.to_string(),
            r.group.to_string(),
            gp.hardness_f.to_string(),
        ];
        row.push(
            gp.stabilizer_spacing_m
                .map_or("none".into(), |s| s.to_string()),
        );
        row.extend(r.drawn.iter().map(|v| v.to_string()));
        for p in &r.observables.points {
            row.push(p.max_radius_mm.to_string());
            row.push(p.peak_axial_velocity_mm_s.to_string());
            row.push(p.contact_fraction.to_string());
        }
        let o = &r.observables;
        row.extend(
            [
                o.max_radius_any_mm,
                o.max_penetration_mm,
                o.bit_speed_fluctuation,
            ]
            .map(|v| v.to_string()),
        );
        w.write_record(&row).map_err(err)?;
    }
    atomic::write(
        path,
        &w.into_inner().map_err(|e| Error::file(path.display(), e))?,
    )
}

/// All outputs of a complete set of records; `results.json` last, so it means "complete".
pub fn write_complete(dir: &Path, plan: &SweepPlan, records: &[InstanceRecord]) -> Result<Value> {
    write_instances_csv(&dir.join("instances.csv"), plan, records)?;
    let results = results_json(plan, records);
    for (g, group) in results["groups"].as_array().unwrap().iter().enumerate() {
        let mean: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["mean"].clone()).unwrap_or_default();
        let p5: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["p5"].clone()).unwrap_or_default();
        let p95: Vec<f64> =
            serde_json::from_value(group["max_radius_mm"]["p95"].clone()).unwrap_or_default();
        let fit = crate::analysis::fit::exponential_fit(&plan.base.measure_points_m, &mean);
        plot::radius_depth(
            &dir.join(format!("radius_depth_group{g}.svg")),
            &format!(
                "f = {}, spacing {}",
                group["hardness_f"],
                group["spacing_m"]
                    .as_f64()
                    .map_or("none".into(), |s| format!("{s} m"))
            ),
            &plan.base.measure_points_m,
            &mean,
            Some((&p5, &p95)),
            fit.as_ref(),
        )?;
    }
    let series: Vec<(String, Vec<(f64, f64)>)> = results["spacing_study"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let sp: Vec<Option<f64>> =
                serde_json::from_value(s["spacings_m"].clone()).unwrap_or_default();
            let pr: Vec<f64> =
                serde_json::from_value(s["exceedance_probability"].clone()).unwrap_or_default();
            let widest = sp.iter().flatten().cloned().fold(0.0, f64::max);
            let pts = sp
                .iter()
                .zip(pr)
                .map(|(s, p)| (s.unwrap_or(widest * 1.25 + 1.0), p))
                .collect();
            (format!("f = {}", s["hardness_f"]), pts)
        })
        .collect();
    plot::lines(
        &dir.join("exceedance.svg"),
        "exceedance probability (none plotted past the widest)",
        "stabilizer spacing (m)",
        "P(radius > limit)",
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
    Ok(results)
}

/// Reads shard folders, checks they belong to one sweep and cover it, and returns the records.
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
        let s: ShardFile =
            serde_json::from_str(&text).map_err(|e| Error::file(path.display(), e))?;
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
    for s in &shards {
        if s.shard.count != count || s.total_instances != total {
            return Err(Error::invalid(
                "shard",
                format!("{}/{}", s.shard.index, s.shard.count),
                "shards were cut differently",
            ));
        }
        have[s.shard.index as usize] = true;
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
    records.dedup_by_key(|r| r.index);
    if records.len() as u32 != total {
        return Err(Error::invalid(
            "records",
            records.len(),
            &format!("expected {total} instances"),
        ));
    }
    Ok((sweep, records))
}
