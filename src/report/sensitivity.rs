//! `sensitivity.json`, `sensitivity.csv` and the index plots of a `[sensitivity]` sweep: per
//! grid point, output and factor, S1 and ST (and S2) with their bootstrap intervals.

use std::path::Path;

use crate::analysis::sobol::Estimate;
use crate::error::{Error, Result};
use crate::output::atomic;
use crate::report::plot;
use crate::sweep::results::sensitivity::{OutputEntry, SensitivityResults};

fn csv_err(path: &Path) -> impl Fn(csv::Error) -> Error + '_ {
    move |e| Error::file(path.display(), e)
}

/// Writes `sensitivity.csv` and one SVG per grid point and output, then `sensitivity.json`.
pub fn write(dir: &Path, sens: &SensitivityResults) -> Result<()> {
    let path = dir.join("sensitivity.csv");
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "group", "grid", "output", "factor", "S1", "S1_low", "S1_high", "ST", "ST_low", "ST_high",
    ])
    .map_err(csv_err(&path))?;
    let many = sens.grid_points.len() > 1;
    // An index that could not be made is an empty cell, as null is in the JSON.
    let num = |x: f64| {
        if x.is_finite() {
            x.to_string()
        } else {
            String::new()
        }
    };
    for gp in &sens.grid_points {
        for out in &gp.outputs {
            let OutputEntry::Indices(out) = out else {
                continue;
            };
            let name = &out.output;
            let mut bars = vec![];
            for f in &out.factors {
                w.write_record([
                    gp.group.to_string(),
                    gp.label.clone(),
                    name.clone(),
                    f.factor.clone(),
                    num(f.s1),
                    num(f.s1_ci[0]),
                    num(f.s1_ci[1]),
                    num(f.st),
                    num(f.st_ci[0]),
                    num(f.st_ci[1]),
                ])
                .map_err(csv_err(&path))?;
                bars.push((
                    f.factor.clone(),
                    Estimate {
                        value: f.s1,
                        ci: f.s1_ci,
                    },
                    Estimate {
                        value: f.st,
                        ci: f.st_ci,
                    },
                ));
            }
            if bars.is_empty() {
                continue;
            }
            let file = if many {
                format!("sensitivity_{name}_group{}.svg", gp.group)
            } else {
                format!("sensitivity_{name}.svg")
            };
            let title = if gp.label.is_empty() {
                format!("Sobol' indices of {name}")
            } else {
                format!("Sobol' indices of {name}, {}", gp.label)
            };
            plot::sensitivity_bars(&dir.join(file), &title, sens.confidence, &mut bars)?;
        }
    }
    atomic::write(
        &path,
        &w.into_inner().map_err(|e| Error::file(path.display(), e))?,
    )?;
    atomic::write_json(&dir.join("sensitivity.json"), sens)
}
