//! The Sobol' indices of a `[sensitivity]` design: per grid point and output, S1 and ST (and
//! S2) with their bootstrap intervals, or why a point has none.

use crate::analysis::sobol::{self, Bootstrap};
use crate::sweep::sensitivity::Sensitivity;
use crate::sweep::table::InstanceRecord;
use crate::sweep::SweepPlan;

/// One output of one grid point, analysed.
pub struct OutputIndices {
    pub mean: f64,
    pub variance: f64,
    pub analysis: sobol::Analysis,
}

/// One output of one grid point: its indices, or why there are none.
fn analyse_output(
    plan: &SweepPlan,
    s: &Sensitivity,
    group: usize,
    k: usize,
    rows: &[&InstanceRecord],
) -> std::result::Result<OutputIndices, String> {
    let output = &s.outputs[k];
    let diverged = rows.iter().filter(|r| r.observables.diverged()).count();
    if diverged > 0 {
        return Err(format!(
            "{diverged} of {} rods diverged: the design is incomplete, no indices",
            rows.len()
        ));
    }
    let y: Vec<f64> = rows
        .iter()
        .map(|r| output.value(&r.observables, plan.spacing.radius_limit_mm))
        .collect();
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let variance = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    // Each (grid point, output) its own resample stream, the same on every run of the file.
    let boot = Bootstrap {
        resamples: s.bootstrap,
        confidence: s.confidence,
        seed: plan.seed ^ ((group as u64) << 32 | k as u64),
    };
    let analysis = sobol::analyse(&y, s.design.factors, s.design.second_order, boot)
        .map_err(|e| e.to_string())?;
    Ok(OutputIndices {
        mean,
        variance,
        analysis,
    })
}

/// Per grid point and output (in `[sensitivity] outputs` order) the indices, or why there are
/// none; None for a sweep without `[sensitivity]`.
pub fn analyses(
    plan: &SweepPlan,
    records: &[InstanceRecord],
) -> Option<Vec<Vec<std::result::Result<OutputIndices, String>>>> {
    let s = plan.sensitivity.as_ref()?;
    let mut by_group: Vec<Vec<&InstanceRecord>> = vec![vec![]; plan.groups.len()];
    for r in records {
        by_group[r.group].push(r);
    }
    Some(
        by_group
            .iter_mut()
            .enumerate()
            .map(|(g, rows)| {
                // Design order: the estimators read the runs by their place in each base row.
                rows.sort_by_key(|r| r.index);
                (0..s.outputs.len())
                    .map(|k| analyse_output(plan, s, g, k, rows))
                    .collect()
            })
            .collect(),
    )
}
