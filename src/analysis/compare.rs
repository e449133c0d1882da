//! Differences between Monte Carlo ensembles with their 95 % intervals and two-sided p-values:
//! the paired t for rods that share their random numbers (common random numbers: rod k of each
//! ensemble sees the same draws and pick loads), Welch's t for independent ensembles, and the
//! one-sample t of a per-rod statistic against zero.

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::analysis::stats::sum_in_order;

/// How an interval was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Student's t on the rod-by-rod differences of two ensembles on common random numbers.
    Paired,
    /// Welch's t (unequal variances, Welch–Satterthwaite degrees of freedom).
    Welch,
    /// Student's t on one per-rod statistic against zero.
    OneSample,
    /// Percentile bootstrap over rods (resampled jointly where they share random numbers).
    Bootstrap,
}

impl Method {
    pub fn describe(self) -> &'static str {
        match self {
            Method::Paired => "paired t (common random numbers)",
            Method::Welch => "Welch's t (independent ensembles)",
            Method::OneSample => "one-sample t over rods",
            Method::Bootstrap => "percentile bootstrap over rods",
        }
    }
}

/// Where an interval lies against zero.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sign {
    Positive,
    Negative,
    /// The interval contains zero, or there is none (fewer than two values).
    Unresolved,
}

/// An estimated difference (or statistic) with its 95 % interval.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Difference {
    /// What is differenced, e.g. "f = 3.7 − f = 4.65".
    pub what: String,
    pub estimate: f64,
    pub ci95: [f64; 2],
    /// Two-sided, against a difference of zero; None for a bootstrap.
    pub p_value: Option<f64>,
    /// Rods (pairs for the paired t, the smaller ensemble for Welch's).
    pub n: usize,
    pub df: Option<f64>,
    pub method: Method,
}

impl Difference {
    pub fn named(mut self, what: impl Into<String>) -> Self {
        self.what = what.into();
        self
    }

    pub fn sign(&self) -> Sign {
        let [lo, hi] = self.ci95;
        if lo > 0.0 {
            Sign::Positive
        } else if hi < 0.0 {
            Sign::Negative
        } else {
            Sign::Unresolved
        }
    }

    /// "+0.12 [+0.05, +0.19]" to `digits` decimals, "n/a" without an interval.
    pub fn text(&self, digits: usize) -> String {
        let d = digits;
        let [lo, hi] = self.ci95;
        if !(lo.is_finite() && hi.is_finite()) {
            return format!("{:+.d$} [n/a]", self.estimate);
        }
        format!("{:+.d$} [{lo:+.d$}, {hi:+.d$}]", self.estimate)
    }
}

fn mean_var(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = sum_in_order(x.iter().copied()) / n;
    let var = sum_in_order(x.iter().map(|v| (v - mean).powi(2))) / (n - 1.0);
    (mean, var)
}

/// The t interval and p-value of an estimate with standard error `se` on `df` degrees of
/// freedom. A zero standard error (every difference the same) gives a point interval: it
/// excludes zero only where the estimate is not zero.
fn t_interval(estimate: f64, se: f64, df: f64) -> ([f64; 2], f64) {
    if !(df >= 1.0 && se.is_finite()) {
        return ([f64::NAN; 2], f64::NAN);
    }
    if se == 0.0 {
        return ([estimate; 2], if estimate == 0.0 { 1.0 } else { 0.0 });
    }
    let t = StudentsT::new(0.0, 1.0, df).expect("df ≥ 1");
    let q = t.inverse_cdf(0.975);
    let p = 2.0 * (1.0 - t.cdf((estimate / se).abs()));
    ([estimate - q * se, estimate + q * se], p)
}

/// The mean of `x` against zero (one-sample t).
pub fn one_sample(x: &[f64]) -> Difference {
    let n = x.len();
    let (mean, var) = mean_var(x);
    let (ci95, p) = t_interval(mean, (var / n as f64).sqrt(), n as f64 - 1.0);
    Difference {
        what: String::new(),
        estimate: mean,
        ci95,
        p_value: Some(p),
        n,
        df: Some(n as f64 - 1.0),
        method: Method::OneSample,
    }
}

/// mean(a − b) over pairs (a[k], b[k]) that share their random numbers.
pub fn paired(a: &[f64], b: &[f64]) -> Difference {
    assert_eq!(a.len(), b.len(), "paired samples of one length");
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    Difference {
        method: Method::Paired,
        ..one_sample(&d)
    }
}

/// mean(a) − mean(b) of independent samples (Welch).
pub fn welch(a: &[f64], b: &[f64]) -> Difference {
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let ((ma, va), (mb, vb)) = (mean_var(a), mean_var(b));
    let (wa, wb) = (va / na, vb / nb);
    let df = (wa + wb).powi(2) / (wa * wa / (na - 1.0) + wb * wb / (nb - 1.0));
    // Two constant samples: no spread, and any df will do for the point interval.
    let df = if df.is_finite() { df } else { na + nb - 2.0 };
    let (ci95, p) = t_interval(ma - mb, (wa + wb).sqrt(), df);
    Difference {
        what: String::new(),
        estimate: ma - mb,
        ci95,
        p_value: Some(p),
        n: a.len().min(b.len()),
        df: Some(df),
        method: Method::Welch,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // R's `sleep` data (Cushny & Peebles): extra sleep under two drugs, the same ten patients.
    const DRUG1: [f64; 10] = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0];
    const DRUG2: [f64; 10] = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4];

    #[test]
    fn welch_matches_r_t_test() {
        // t.test(extra ~ group, data = sleep): df = 17.776, p = 0.07939,
        // 95 % CI −3.3654832 to 0.2054832.
        let d = welch(&DRUG1, &DRUG2);
        assert!((d.estimate + 1.58).abs() < 1e-12);
        assert!((d.df.unwrap() - 17.776).abs() < 1e-3, "{d:?}");
        assert!((d.p_value.unwrap() - 0.07939).abs() < 1e-5, "{d:?}");
        assert!((d.ci95[0] + 3.3654832).abs() < 1e-6, "{d:?}");
        assert!((d.ci95[1] - 0.2054832).abs() < 1e-6, "{d:?}");
        assert_eq!(d.sign(), Sign::Unresolved);
    }

    #[test]
    fn paired_matches_r_t_test() {
        // t.test(extra ~ group, data = sleep, paired = TRUE): t = −4.0621, df = 9,
        // p = 0.002833, 95 % CI −2.4598858 to −0.7001142: pairing resolves what Welch cannot.
        let d = paired(&DRUG1, &DRUG2);
        assert_eq!(d.df, Some(9.0));
        assert!((d.p_value.unwrap() - 0.002833).abs() < 1e-6, "{d:?}");
        assert!((d.ci95[0] + 2.4598858).abs() < 1e-6, "{d:?}");
        assert!((d.ci95[1] + 0.7001142).abs() < 1e-6, "{d:?}");
        assert_eq!(d.sign(), Sign::Negative);
        assert_eq!(paired(&DRUG2, &DRUG1).sign(), Sign::Positive);
    }

    #[test]
    fn degenerate_samples_have_honest_intervals() {
        // One value: no spread to estimate, so nothing is resolved.
        assert_eq!(one_sample(&[2.0]).sign(), Sign::Unresolved);
        // Identical differences: a point interval, resolved only away from zero.
        assert_eq!(paired(&[1.0, 2.0], &[1.0, 2.0]).sign(), Sign::Unresolved);
        assert_eq!(paired(&[1.5, 2.5], &[1.0, 2.0]).sign(), Sign::Positive);
    }
}
