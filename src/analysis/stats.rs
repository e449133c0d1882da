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
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// SE of quantile q: half the distance between the order statistics at n·q ± √(n·q(1−q)).
fn quantile_se(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len() as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let spread = (n * q * (1.0 - q)).sqrt() / n;
    0.5 * (quantile_sorted(sorted, (q + spread).min(1.0))
        - quantile_sorted(sorted, (q - spread).max(0.0)))
}

pub fn summarise(values: &[f64]) -> Summary {
    let n = values.len() as f64;
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let mean = values.iter().sum::<f64>() / n;
    let var = if values.len() > 1 {
        values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    Summary {
        mean,
        std: var.sqrt(),
        p5: quantile_sorted(&sorted, 0.05),
        p50: quantile_sorted(&sorted, 0.5),
        p95: quantile_sorted(&sorted, 0.95),
        mean_se: (var / n).sqrt(),
        p5_se: quantile_se(&sorted, 0.05),
        p50_se: quantile_se(&sorted, 0.5),
        p95_se: quantile_se(&sorted, 0.95),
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
