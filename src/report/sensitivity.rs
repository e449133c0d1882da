//! `sensitivity.json`, `sensitivity.csv` and the index plots of a `[sensitivity]` sweep: per
//! grid point, output and factor, S1 and ST (and S2) with their bootstrap intervals.

use std::path::Path;

use serde_json::{json, Value};

use crate::analysis::sobol::Estimate;
use crate::error::{Error, Result};
use crate::output::atomic;
use crate::report::plot;
use crate::sweep::results::sensitivity::{analyses, OutputIndices};
use crate::sweep::sensitivity::Sensitivity;
use crate::sweep::table::InstanceRecord;
use crate::sweep::SweepPlan;

fn pair(e: &Estimate) -> (f64, [f64; 2]) {
    (e.value, e.ci)
}

/// One output's entry of `sensitivity.json`.
fn output_entry(
    s: &Sensitivity,
    name: &str,
    result: &std::result::Result<OutputIndices, String>,
) -> Value {
    let o = match result {
        Err(why) => return json!({"output": name, "error": why}),
        Ok(o) => o,
    };
    let a = &o.analysis;
    let factors: Vec<Value> = s
        .factors
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let ((s1, s1_ci), (st, st_ci)) = (pair(&a.s1[i]), pair(&a.st[i]));
            json!({"factor": f, "S1": s1, "S1_ci": s1_ci, "ST": st, "ST_ci": st_ci})
        })
        .collect();
    let mut entry = json!({
        "output": name,
        "mean": o.mean,
        "variance": o.variance,
        "constant": o.variance == 0.0,
        "factors": factors,
    });
    if let Some(m) = &a.s2 {
        let mut s2 = vec![];
        for (j, row) in m.iter().enumerate() {
            for (k, e) in row.iter().enumerate() {
                if let Some(e) = e {
                    s2.push(json!({
                        "factors": [s.factors[j], s.factors[k]],
                        "S2": e.value,
                        "S2_ci": e.ci,
                    }));
                }
            }
        }
        entry["S2"] = json!(s2);
    }
    entry
}

/// The whole `sensitivity.json`, or None for a sweep without `[sensitivity]`.
pub fn sensitivity_json(plan: &SweepPlan, records: &[InstanceRecord]) -> Option<Value> {
    let s = plan.sensitivity.as_ref()?;
    let grid_points: Vec<Value> = analyses(plan, records)?
        .iter()
        .enumerate()
        .map(|(g, outputs)| {
            let outputs: Vec<Value> = outputs
                .iter()
                .zip(&s.outputs)
                .map(|(result, output)| output_entry(s, &output.name, result))
                .collect();
            json!({
                "group": g,
                "grid": plan.groups[g].values.iter().map(|(k, v)| (k.clone(), json!(v))).collect::<serde_json::Map<_, _>>(),
                "label": plan.groups[g].label(),
                "outputs": outputs,
            })
        })
        .collect();
    Some(json!({
        "method": "sobol",
        "estimators": {
            "S1": "Saltelli et al. (2010)",
            "ST": "Jansen (1999)",
            "S2": "Saltelli (2002)",
            "ci": "percentile bootstrap over the base rows",
            "normalisation": "outputs centred and scaled over all runs of the grid point, as SALib",
        },
        "design": "Saltelli, Owen-scrambled Sobol' sequence (sobol_burley)",
        "N": s.design.base_rows,
        "runs": s.runs(),
        "bootstrap": s.bootstrap,
        "confidence": s.confidence,
        "second_order": s.design.second_order,
        "factors": s.factors,
        "grid_points": grid_points,
    }))
}

fn csv_err(path: &Path) -> impl Fn(csv::Error) -> Error + '_ {
    move |e| Error::file(path.display(), e)
}

/// Writes `sensitivity.csv` and one SVG per grid point and output, then `sensitivity.json`.
pub fn write(dir: &Path, json: &Value) -> Result<()> {
    let path = dir.join("sensitivity.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "group", "grid", "output", "factor", "S1", "S1_low", "S1_high", "ST", "ST_low", "ST_high",
    ])
    .map_err(csv_err(&path))?;
    let points = json["grid_points"].as_array().cloned().unwrap_or_default();
    let many = points.len() > 1;
    let num = |v: &Value| v.as_f64().map_or(String::new(), |x| x.to_string());
    for gp in &points {
        let label = gp["label"].as_str().unwrap_or("").to_string();
        for out in gp["outputs"].as_array().into_iter().flatten() {
            let name = out["output"].as_str().unwrap_or("?");
            let mut bars = vec![];
            for f in out["factors"].as_array().into_iter().flatten() {
                w.write_record([
                    gp["group"].to_string(),
                    label.clone(),
                    name.to_string(),
                    f["factor"].as_str().unwrap_or("?").to_string(),
                    num(&f["S1"]),
                    num(&f["S1_ci"][0]),
                    num(&f["S1_ci"][1]),
                    num(&f["ST"]),
                    num(&f["ST_ci"][0]),
                    num(&f["ST_ci"][1]),
                ])
                .map_err(csv_err(&path))?;
                let est = |k: &str| Estimate {
                    value: f[k].as_f64().unwrap_or(f64::NAN),
                    ci: [
                        f[format!("{k}_ci")][0].as_f64().unwrap_or(f64::NAN),
                        f[format!("{k}_ci")][1].as_f64().unwrap_or(f64::NAN),
                    ],
                };
                bars.push((
                    f["factor"].as_str().unwrap_or("?").to_string(),
                    est("S1"),
                    est("ST"),
                ));
            }
            if bars.is_empty() {
                continue;
            }
            let file = if many {
                format!("sensitivity_{name}_group{}.svg", gp["group"])
            } else {
                format!("sensitivity_{name}.svg")
            };
            let title = if label.is_empty() {
                format!("Sobol' indices of {name}")
            } else {
                format!("Sobol' indices of {name}, {label}")
            };
            plot::sensitivity_bars(
                &dir.join(file),
                &title,
                json["confidence"].as_f64().unwrap_or(0.95),
                &mut bars,
            )?;
        }
    }
    atomic::write(
        &path,
        &w.into_inner().map_err(|e| Error::file(path.display(), e))?,
    )?;
    atomic::write_json(&dir.join("sensitivity.json"), json)
}
