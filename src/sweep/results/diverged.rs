//! The account of a table's diverged rods, by which a run is refused (no `results.json`) or,
//! with `[sweep] allow_diverged`, flagged: the one account every command that runs a sweep's
//! rods gives (`sweep`, `merge`, `reproduce`).

use crate::error::Result;
use crate::sweep::plan::SweepPlan;
use crate::sweep::table::source::TableSource;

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
    // The drawn rod's own parameters say what likely made it diverge.
    let (rod, _) = plan.instance(index)?;
    Ok(Some(format!(
        "{} of {rows_seen} instances diverged: {}; the first, instance {index} ({}), at t = {t:.4} s ({})",
        per_group.values().sum::<usize>(),
        groups.join(", "),
        plan.describe(index, &drawn),
        crate::model::limits::likely_divergence_cause(&rod),
    )))
}
