//! The Sobol' indices of a `[sensitivity]` design: per grid point and output, S1 and ST (and
//! S2) with their bootstrap intervals, or why a point has none.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::analysis::sobol::{self, Bootstrap};
use crate::output::json::{nan_as_null_pair, nan_as_null_scalar};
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

/// `sensitivity.json`: per grid point and output, the indices with their intervals, or why
/// there are none. Fields in the order the file has always had them (sorted).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SensitivityResults {
    #[serde(rename = "N")]
    pub base_rows: u32,
    pub bootstrap: u32,
    pub confidence: f64,
    pub design: String,
    pub estimators: Estimators,
    pub factors: Vec<String>,
    pub grid_points: Vec<GridPointIndices>,
    pub method: String,
    pub runs: u64,
    pub second_order: bool,
}

/// Which estimator each index comes from (the file's record of its method).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimators {
    #[serde(rename = "S1")]
    pub s1: String,
    #[serde(rename = "S2")]
    pub s2: String,
    #[serde(rename = "ST")]
    pub st: String,
    pub ci: String,
    pub normalisation: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GridPointIndices {
    /// The grid axes' values (null: no stabilizers).
    pub grid: BTreeMap<String, Option<f64>>,
    pub group: usize,
    pub label: String,
    pub outputs: Vec<OutputEntry>,
}

/// One output of one grid point: its indices, or why it has none.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum OutputEntry {
    Refused { error: String, output: String },
    Indices(OutputIndicesEntry),
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutputIndicesEntry {
    #[serde(rename = "S2", skip_serializing_if = "Option::is_none", default)]
    pub s2: Option<Vec<SecondOrder>>,
    /// The output did not vary over the design: its indices are not defined.
    pub constant: bool,
    pub factors: Vec<FactorIndices>,
    #[serde(with = "nan_as_null_scalar")]
    pub mean: f64,
    pub output: String,
    #[serde(with = "nan_as_null_scalar")]
    pub variance: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FactorIndices {
    #[serde(rename = "S1", with = "nan_as_null_scalar")]
    pub s1: f64,
    #[serde(rename = "S1_ci", with = "nan_as_null_pair")]
    pub s1_ci: [f64; 2],
    #[serde(rename = "ST", with = "nan_as_null_scalar")]
    pub st: f64,
    #[serde(rename = "ST_ci", with = "nan_as_null_pair")]
    pub st_ci: [f64; 2],
    pub factor: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SecondOrder {
    #[serde(rename = "S2", with = "nan_as_null_scalar")]
    pub s2: f64,
    #[serde(rename = "S2_ci", with = "nan_as_null_pair")]
    pub s2_ci: [f64; 2],
    pub factors: [String; 2],
}

impl OutputEntry {
    pub fn output(&self) -> &str {
        match self {
            OutputEntry::Refused { output, .. } => output,
            OutputEntry::Indices(i) => &i.output,
        }
    }

    fn of(
        s: &Sensitivity,
        name: &str,
        result: &std::result::Result<OutputIndices, String>,
    ) -> Self {
        let o = match result {
            Err(why) => {
                return OutputEntry::Refused {
                    error: why.clone(),
                    output: name.to_string(),
                }
            }
            Ok(o) => o,
        };
        let a = &o.analysis;
        let factors = s
            .factors
            .iter()
            .enumerate()
            .map(|(i, f)| FactorIndices {
                s1: a.s1[i].value,
                s1_ci: a.s1[i].ci,
                st: a.st[i].value,
                st_ci: a.st[i].ci,
                factor: f.clone(),
            })
            .collect();
        let s2 = a.s2.as_ref().map(|m| {
            let mut pairs = vec![];
            for (j, row) in m.iter().enumerate() {
                for (k, e) in row.iter().enumerate() {
                    if let Some(e) = e {
                        pairs.push(SecondOrder {
                            s2: e.value,
                            s2_ci: e.ci,
                            factors: [s.factors[j].clone(), s.factors[k].clone()],
                        });
                    }
                }
            }
            pairs
        });
        OutputEntry::Indices(OutputIndicesEntry {
            s2,
            constant: o.variance == 0.0,
            factors,
            mean: o.mean,
            output: name.to_string(),
            variance: o.variance,
        })
    }
}

impl SensitivityResults {
    /// The whole file, or None for a sweep without `[sensitivity]`.
    pub fn of(plan: &SweepPlan, records: &[InstanceRecord]) -> Option<Self> {
        let s = plan.sensitivity.as_ref()?;
        let grid_points = analyses(plan, records)?
            .iter()
            .enumerate()
            .map(|(g, outputs)| GridPointIndices {
                grid: plan.groups[g].values.iter().cloned().collect(),
                group: g,
                label: plan.groups[g].label(),
                outputs: outputs
                    .iter()
                    .zip(&s.outputs)
                    .map(|(result, output)| OutputEntry::of(s, &output.name, result))
                    .collect(),
            })
            .collect();
        Some(SensitivityResults {
            base_rows: s.design.base_rows,
            bootstrap: s.bootstrap,
            confidence: s.confidence,
            design: "Saltelli, Owen-scrambled Sobol' sequence (sobol_burley)".into(),
            estimators: Estimators {
                s1: "Saltelli et al. (2010)".into(),
                s2: "Saltelli (2002)".into(),
                st: "Jansen (1999)".into(),
                ci: "percentile bootstrap over the base rows".into(),
                normalisation:
                    "outputs centred and scaled over all runs of the grid point, as SALib".into(),
            },
            factors: s.factors.clone(),
            grid_points,
            method: "sobol".into(),
            runs: s.runs() as u64,
            second_order: s.design.second_order,
        })
    }
}
