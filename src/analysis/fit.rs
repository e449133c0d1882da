//! The depth–radius law r(d) = a·e^(b·d), fitted by least squares on ln r.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ExpFit {
    pub a_mm: f64,
    pub b_per_m: f64,
    /// Coefficient of determination of the log-linear fit.
    pub r2: f64,
    /// 95 % confidence interval for b (Student t on the log-linear regression); `None` with
    /// fewer than three points.
    pub b_ci95: Option<[f64; 2]>,
}

/// Fits r = a·e^(b·d) to points with r > 0 (others are skipped); `None` if fewer than two remain
/// or the depths are all equal.
pub fn exponential_fit(depth_m: &[f64], radius_mm: &[f64]) -> Option<ExpFit> {
    let pts: Vec<(f64, f64)> = depth_m
        .iter()
        .zip(radius_mm)
        .filter(|(_, &r)| r > 0.0 && r.is_finite())
        .map(|(&d, &r)| (d, r.ln()))
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    let ln_a = my - b * mx;
    let sse: f64 = pts.iter().map(|p| (p.1 - ln_a - b * p.0).powi(2)).sum();
    let r2 = if syy > 0.0 { 1.0 - sse / syy } else { 1.0 };
    let b_ci95 = (n >= 3).then(|| {
        let se = (sse / (nf - 2.0) / sxx).sqrt();
        let t = StudentsT::new(0.0, 1.0, nf - 2.0)
            .map(|d| d.inverse_cdf(0.975))
            .unwrap_or(f64::NAN);
        [b - t * se, b + t * se]
    });
    Some(ExpFit {
        a_mm: ln_a.exp(),
        b_per_m: b,
        r2,
        b_ci95,
    })
}
