//! Variance-based sensitivity indices from a Saltelli design: first order by Saltelli et al.
//! (2010), total order by Jansen (1999), second order by Saltelli (2002), the same estimators
//! on the same numbers as SALib's `analyze.sobol` (tested against it), with percentile
//! intervals from a seeded bootstrap over the base rows.
//!
//! The outputs of one design come in SALib's row order: per base row j, the runs of A_j, of
//! A_B^(1)_j … A_B^(d)_j (A with column i from B), with second order of B_A^(1)_j … B_A^(d)_j
//! (B with column i from A), and of B_j.

use serde::Serialize;

use crate::analysis::stats::quantile_sorted;
use crate::error::{Error, Result};
use crate::rng;

/// Runs per base row: d + 2, or 2d + 2 with second-order indices.
pub fn runs_per_row(factors: usize, second_order: bool) -> usize {
    if second_order {
        2 * factors + 2
    } else {
        factors + 2
    }
}

/// Whether run `column` of a base row takes factor `factor` from matrix B (else from A).
pub fn takes_from_b(column: usize, factor: usize, factors: usize, second_order: bool) -> bool {
    let last = runs_per_row(factors, second_order) - 1;
    match column {
        0 => false,
        c if c == last => true,
        c if c <= factors => factor == c - 1,
        c => factor != c - 1 - factors,
    }
}

/// The most base rows: `sobol_burley` gives 2^16 points per sequence.
pub const MAX_BASE_ROWS: u32 = 1 << 16;
/// The most factors: A and B take one Sobol' dimension each per factor.
pub const MAX_FACTORS: usize = (sobol_burley::NUM_DIMENSIONS / 2) as usize;

/// A Saltelli design: `base_rows` rows of A and B from one Owen-scrambled Sobol' sequence of
/// 2·`factors` dimensions (A: dimensions 0..d, B: d..2d), and the cross matrices between them.
/// Every run's point is a function of (seed, run) alone, as every other draw of the engine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    pub base_rows: u32,
    pub factors: usize,
    pub second_order: bool,
    pub seed: u32,
}

impl Design {
    pub fn runs_per_row(&self) -> u32 {
        runs_per_row(self.factors, self.second_order) as u32
    }

    pub fn runs(&self) -> u32 {
        self.base_rows * self.runs_per_row()
    }

    /// (base row, column within the row) of run `run`.
    pub fn row_and_column(&self, run: u32) -> (u32, usize) {
        let step = self.runs_per_row();
        (run / step, (run % step) as usize)
    }

    /// Whether run `run` takes factor `factor` from B.
    pub fn from_b(&self, run: u32, factor: usize) -> bool {
        let (_, column) = self.row_and_column(run);
        takes_from_b(column, factor, self.factors, self.second_order)
    }

    /// Factor `factor`'s coordinate in (0, 1) for run `run`.
    pub fn unit(&self, run: u32, factor: usize) -> f64 {
        let (row, _) = self.row_and_column(run);
        let dim = if self.from_b(run, factor) {
            self.factors + factor
        } else {
            factor
        };
        let u = sobol_burley::sample(row, dim as u32, self.seed) as f64;
        // Centre of the f32's 2^-24 cell: never exactly 0, where an inverse CDF is infinite.
        (u + 0.5 / 16_777_216.0).min(1.0 - 0.5 / 16_777_216.0)
    }
}

/// The point estimates of one output's indices.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Indices {
    pub s1: Vec<f64>,
    pub st: Vec<f64>,
    /// `s2[j][k]` for j < k (the rest NaN), with second order.
    pub s2: Option<Vec<Vec<f64>>>,
}

/// One output's rows, split into the design's matrices (standardised as SALib does).
struct Split {
    a: Vec<f64>,
    b: Vec<f64>,
    ab: Vec<Vec<f64>>,
    ba: Vec<Vec<f64>>,
}

fn split(y: &[f64], factors: usize, second_order: bool) -> Result<Split> {
    let step = runs_per_row(factors, second_order);
    if y.is_empty() || !y.len().is_multiple_of(step) {
        return Err(Error::invalid(
            "sensitivity",
            format!("{} runs", y.len()),
            &format!("not a whole number of base rows of {step} runs"),
        ));
    }
    if let Some(bad) = y.iter().position(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "sensitivity",
            format!("run {bad}"),
            "has no finite output (a diverged rod breaks the design)",
        ));
    }
    // Centred and scaled over every run, as SALib does: the first-order estimator is not
    // invariant to a shift of the output.
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    let scale = if sd > 0.0 { sd } else { 1.0 };
    let z: Vec<f64> = y.iter().map(|v| (v - mean) / scale).collect();
    let col = |c: usize| -> Vec<f64> { z.iter().skip(c).step_by(step).copied().collect() };
    Ok(Split {
        a: col(0),
        b: col(step - 1),
        ab: (0..factors).map(|i| col(i + 1)).collect(),
        ba: if second_order {
            (0..factors).map(|i| col(i + 1 + factors)).collect()
        } else {
            vec![]
        },
    })
}

/// The population variance of A and B together; None when the output is constant there.
fn variance(a: &[f64], b: &[f64], rows: &[usize]) -> Option<f64> {
    let n = 2.0 * rows.len() as f64;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut sum = 0.0;
    for &r in rows {
        for v in [a[r], b[r]] {
            lo = lo.min(v);
            hi = hi.max(v);
            sum += v;
        }
    }
    if hi - lo == 0.0 {
        return None;
    }
    let mean = sum / n;
    let ss: f64 = rows
        .iter()
        .map(|&r| (a[r] - mean).powi(2) + (b[r] - mean).powi(2))
        .sum();
    Some(ss / n)
}

fn mean_over(rows: &[usize], f: impl Fn(usize) -> f64) -> f64 {
    rows.iter().map(|&r| f(r)).sum::<f64>() / rows.len() as f64
}

/// The indices over the base rows `rows` (all rows, or a bootstrap resample). A constant
/// output has every index 0, as in SALib.
fn estimate(s: &Split, rows: &[usize], second_order: bool) -> Indices {
    let d = s.ab.len();
    let Some(v) = variance(&s.a, &s.b, rows) else {
        return Indices {
            s1: vec![0.0; d],
            st: vec![0.0; d],
            s2: second_order.then(|| vec![vec![0.0; d]; d]),
        };
    };
    let (a, b) = (&s.a, &s.b);
    let first = |ab: &[f64]| mean_over(rows, |r| b[r] * (ab[r] - a[r])) / v;
    let s1: Vec<f64> = s.ab.iter().map(|ab| first(ab)).collect();
    let st: Vec<f64> =
        s.ab.iter()
            .map(|ab| 0.5 * mean_over(rows, |r| (a[r] - ab[r]).powi(2)) / v)
            .collect();
    let s2 = second_order.then(|| {
        let mut m = vec![vec![f64::NAN; d]; d];
        for j in 0..d {
            for k in j + 1..d {
                let (baj, abk) = (&s.ba[j], &s.ab[k]);
                let vjk = mean_over(rows, |r| baj[r] * abk[r] - a[r] * b[r]) / v;
                m[j][k] = vjk - s1[j] - s1[k];
            }
        }
        m
    });
    Indices { s1, st, s2 }
}

/// The point estimates of one output's indices from its runs in design order.
pub fn indices(y: &[f64], factors: usize, second_order: bool) -> Result<Indices> {
    let s = split(y, factors, second_order)?;
    let rows: Vec<usize> = (0..s.a.len()).collect();
    Ok(estimate(&s, &rows, second_order))
}

/// An estimate with its bootstrap percentile interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub value: f64,
    pub ci: [f64; 2],
}

/// One output's indices with intervals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Analysis {
    pub s1: Vec<Estimate>,
    pub st: Vec<Estimate>,
    /// `s2[j][k]` for j < k, with second order.
    pub s2: Option<Vec<Vec<Option<Estimate>>>>,
}

/// How the intervals are made.
#[derive(Clone, Copy, Debug)]
pub struct Bootstrap {
    pub resamples: u32,
    pub confidence: f64,
    pub seed: u64,
}

fn interval(mut values: Vec<f64>, confidence: f64) -> [f64; 2] {
    values.sort_by(f64::total_cmp);
    let tail = (1.0 - confidence) / 2.0;
    [
        quantile_sorted(&values, tail),
        quantile_sorted(&values, 1.0 - tail),
    ]
}

/// The indices of one output with percentile intervals from `boot.resamples` resamples of the
/// base rows with replacement. Resample k's rows come from the generator keyed by
/// (`boot.seed`, k) alone, so the same run gives the same intervals on any machine. Estimates
/// are reported as estimated: a negative or above-one value is not clipped.
pub fn analyse(y: &[f64], factors: usize, second_order: bool, boot: Bootstrap) -> Result<Analysis> {
    let s = split(y, factors, second_order)?;
    let n = s.a.len();
    let all: Vec<usize> = (0..n).collect();
    let point = estimate(&s, &all, second_order);
    let resamples: Vec<Indices> = (0..boot.resamples)
        .map(|k| {
            let rows: Vec<usize> = (0..n as u32)
                .map(|i| {
                    let w = rng::block(boot.seed, k, rng::stream::BOOTSTRAP, i);
                    let u = ((w[0] as u64) << 32) | w[1] as u64;
                    (u % n as u64) as usize
                })
                .collect();
            estimate(&s, &rows, second_order)
        })
        .collect();
    let with_ci = |value: f64, pick: &dyn Fn(&Indices) -> f64| Estimate {
        value,
        ci: if resamples.is_empty() {
            [f64::NAN, f64::NAN]
        } else {
            interval(resamples.iter().map(pick).collect(), boot.confidence)
        },
    };
    let s1 = (0..factors)
        .map(|i| with_ci(point.s1[i], &|r: &Indices| r.s1[i]))
        .collect();
    let st = (0..factors)
        .map(|i| with_ci(point.st[i], &|r: &Indices| r.st[i]))
        .collect();
    let s2 = point.s2.as_ref().map(|m| {
        (0..factors)
            .map(|j| {
                (0..factors)
                    .map(|k| {
                        (k > j).then(|| {
                            with_ci(m[j][k], &|r: &Indices| {
                                r.s2.as_ref().map_or(f64::NAN, |x| x[j][k])
                            })
                        })
                    })
                    .collect()
            })
            .collect()
    });
    Ok(Analysis { s1, st, s2 })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_follow_salibs_layout() {
        // d = 2 without second order: A, AB1, AB2, B.
        let from_b: Vec<[bool; 2]> = (0..4)
            .map(|c| [0, 1].map(|f| takes_from_b(c, f, 2, false)))
            .collect();
        assert_eq!(
            from_b,
            vec![[false, false], [true, false], [false, true], [true, true]]
        );
        // With second order: A, AB1, AB2, BA1, BA2, B.
        assert_eq!(
            [0, 1].map(|f| takes_from_b(3, f, 2, true)),
            [false, true],
            "BA1 is B with column 1 from A"
        );
        assert_eq!([0, 1].map(|f| takes_from_b(5, f, 2, true)), [true, true]);
    }

    #[test]
    fn a_wrong_run_count_or_a_nan_is_refused() {
        assert!(indices(&[1.0; 7], 2, false).is_err());
        let mut y = vec![1.0, 2.0, 3.0, 4.0];
        y[2] = f64::NAN;
        assert!(indices(&y, 2, false).is_err());
    }
}
