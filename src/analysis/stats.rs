//! Ensemble statistics with Monte Carlo standard errors, and binomial intervals.

use serde::{Deserialize, Serialize};

/// Mean, standard deviation and quantiles of a sample, each with its standard error.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub mean: f64,
    pub std: f64,
    pub p5: f64,
    pub p50: f64,
    pub p95: f64,
    /// std/√n.
    pub mean_se: f64,
    /// Standard errors of the quantiles from the order statistics' binomial spread.
    pub p5_se: f64,
    pub p50_se: f64,
    pub p95_se: f64,
}

/// Linear-interpolated quantile of sorted data (type 7).
pub fn quantile_sorted(sorted: &[f64], q: f64) -> f64 {
    quantile_at(sorted.len(), q, &|i| sorted[i])
}

/// `quantile_sorted` of n values whose i-th smallest is `x(i)`: one formula for a sorted
/// slice and for order statistics selected from a stream (`analysis::streamed`).
fn quantile_at(n: usize, q: f64, x: &dyn Fn(usize) -> f64) -> f64 {
    if n == 0 {
        return f64::NAN;
    }
    let h = (n - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    let (a, b) = (x(lo), x(hi));
    a + (h - lo as f64) * (b - a)
}

/// SE of quantile q: half the distance between the order statistics at n·q ± √(n·q(1−q)).
fn quantile_se_at(n: usize, q: f64, x: &dyn Fn(usize) -> f64) -> f64 {
    let nf = n as f64;
    if nf < 2.0 {
        return f64::NAN;
    }
    let spread = (nf * q * (1.0 - q)).sqrt() / nf;
    0.5 * (quantile_at(n, (q + spread).min(1.0), x) - quantile_at(n, (q - spread).max(0.0), x))
}

/// The sum in order from −0.0, as `Iterator::sum` adds: the streamed and in-memory means agree
/// to the bit.
pub fn sum_in_order(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(-0.0, |a, b| a + b)
}

/// The summary of n values from their mean, their sum of squared deviations from it, and
/// their order statistics (`x(i)`: the i-th smallest).
pub fn summary_from(
    n: usize,
    mean: f64,
    squared_deviations: f64,
    x: &dyn Fn(usize) -> f64,
) -> Summary {
    let var = if n > 1 {
        squared_deviations / (n as f64 - 1.0)
    } else {
        0.0
    };
    Summary {
        mean,
        std: var.sqrt(),
        p5: quantile_at(n, 0.05, x),
        p50: quantile_at(n, 0.5, x),
        p95: quantile_at(n, 0.95, x),
        mean_se: (var / n as f64).sqrt(),
        p5_se: quantile_se_at(n, 0.05, x),
        p50_se: quantile_se_at(n, 0.5, x),
        p95_se: quantile_se_at(n, 0.95, x),
    }
}

/// The ranks (0-based, ascending, without repeats) whose order statistics `summary_from` reads
/// for n values.
pub fn ranks_read(n: usize) -> Vec<usize> {
    let read = std::cell::RefCell::new(std::collections::BTreeSet::new());
    summary_from(n, 0.0, 0.0, &|i| {
        read.borrow_mut().insert(i);
        0.0
    });
    read.into_inner().into_iter().collect()
}

pub fn summarise(values: &[f64]) -> Summary {
    let n = values.len();
    let mean = sum_in_order(values.iter().copied()) / n as f64;
    let deviations = if n > 1 {
        sum_in_order(values.iter().map(|v| (v - mean).powi(2)))
    } else {
        0.0
    };
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.total_cmp(b));
    summary_from(n, mean, deviations, &|i| sorted[i])
}

/// A Monte Carlo mean with its 95 % interval: mean ± 1.96 standard errors (the normal
/// approximation).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MeanCi {
    pub mean: f64,
    pub ci95: [f64; 2],
}

impl MeanCi {
    /// The mean of `values` with its interval; with fewer than two values there is no spread
    /// to estimate, so the interval is NaN (null in JSON, "n/a" in text), never of zero width.
    pub fn of(values: &[f64]) -> Self {
        let s = summarise(values);
        let half = if values.len() < 2 {
            f64::NAN
        } else {
            1.96 * s.mean_se
        };
        MeanCi {
            mean: s.mean,
            ci95: [s.mean - half, s.mean + half],
        }
    }

    /// Whether the interval exists (two values or more).
    pub fn has_interval(&self) -> bool {
        self.ci95.iter().all(|v| v.is_finite())
    }

    /// Mean and interval times `k`.
    pub fn scaled(self, k: f64) -> Self {
        MeanCi {
            mean: self.mean * k,
            ci95: [self.ci95[0] * k, self.ci95[1] * k],
        }
    }

    /// "mean [low, high]" to `digits` decimals; "n/a" for a mean of no values and for an
    /// interval of fewer than two.
    pub fn text(&self, digits: usize) -> String {
        let d = digits;
        match (self.mean.is_finite(), self.has_interval()) {
            (false, _) => "n/a".into(),
            (true, false) => format!("{:.d$} [n/a: under 2 samples]", self.mean),
            (true, true) => format!(
                "{:.d$} [{:.d$}, {:.d$}]",
                self.mean, self.ci95[0], self.ci95[1]
            ),
        }
    }
}

/// Wilson score interval (95 %) for k successes in n trials.
pub fn wilson95(k: u64, n: u64) -> [f64; 2] {
    wilson_z(k, n, 1.959_963_984_540_054)
}

/// Wilson score interval for k successes in n trials at the normal quantile `z`.
pub fn wilson_z(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (nf, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / nf;
    let centre = (p + z * z / (2.0 * nf)) / denom;
    let half = z * (p * (1.0 - p) / nf + z * z / (4.0 * nf * nf)).sqrt() / denom;
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile_sorted(&v, 0.5), 3.0);
        assert_eq!(quantile_sorted(&v, 0.25), 2.0);
        assert!((quantile_sorted(&v, 0.1) - 1.4).abs() < 1e-12);
        assert!(quantile_sorted(&[], 0.5).is_nan());
    }

    #[test]
    fn wilson_intervals_match_published_values() {
        // Newcombe (1998), Table I: 0/10 → [0, 0.2775], 1/10 → [0.0179, 0.4042].
        let [lo, hi] = wilson95(0, 10);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-4, "{hi}");
        let [lo, hi] = wilson95(1, 10);
        assert!(
            (lo - 0.0179).abs() < 1e-4 && (hi - 0.4042).abs() < 1e-4,
            "{lo} {hi}"
        );
        assert_eq!(wilson95(0, 0), [0.0, 1.0]);
    }
}
