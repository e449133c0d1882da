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
    let mut fit = FitPasses::default();
    while fit.needs_pass() {
        for (&d, &r) in depth_m.iter().zip(radius_mm) {
            fit.feed(d, r);
        }
        fit.end_pass();
    }
    fit.finish()
}

/// `exponential_fit` fed point by point over three passes (the means, the centred sums, the
/// residuals), so that a fit over a whole table needs no copy of its points; the same
/// arithmetic in the same order, so the same bits.
#[derive(Clone, Debug)]
pub struct FitPasses {
    pass: u8,
    n: usize,
    sx: f64,
    sy: f64,
    mx: f64,
    my: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
    sse: f64,
}

impl Default for FitPasses {
    fn default() -> Self {
        // Sums from −0.0, as `Iterator::sum`'s.
        FitPasses {
            pass: 0,
            n: 0,
            sx: -0.0,
            sy: -0.0,
            mx: 0.0,
            my: 0.0,
            sxx: -0.0,
            sxy: -0.0,
            syy: -0.0,
            sse: -0.0,
        }
    }
}

impl FitPasses {
    pub fn needs_pass(&self) -> bool {
        self.pass < 3
    }

    /// One (depth, radius) point, in the same order every pass.
    #[inline]
    pub fn feed(&mut self, d: f64, r: f64) {
        if !(r > 0.0 && r.is_finite()) {
            return;
        }
        let y = r.ln();
        match self.pass {
            0 => {
                self.n += 1;
                self.sx += d;
                self.sy += y;
            }
            1 => {
                self.sxx += (d - self.mx).powi(2);
                self.sxy += (d - self.mx) * (y - self.my);
                self.syy += (y - self.my).powi(2);
            }
            2 => {
                let b = self.sxy / self.sxx;
                let ln_a = self.my - b * self.mx;
                self.sse += (y - ln_a - b * d).powi(2);
            }
            _ => {}
        }
    }

    pub fn end_pass(&mut self) {
        if self.pass == 0 {
            let nf = self.n as f64;
            self.mx = self.sx / nf;
            self.my = self.sy / nf;
        }
        self.pass += 1;
        // Too few points, or one depth: no fit, and no further pass.
        if self.n < 2 || (self.pass == 2 && self.sxx <= 0.0) {
            self.pass = 3;
        }
    }

    pub fn finish(&self) -> Option<ExpFit> {
        let n = self.n;
        if n < 2 || self.sxx <= 0.0 {
            return None;
        }
        let nf = n as f64;
        let b = self.sxy / self.sxx;
        let ln_a = self.my - b * self.mx;
        let sse = self.sse;
        let r2 = if self.syy > 0.0 {
            1.0 - sse / self.syy
        } else {
            1.0
        };
        let b_ci95 = (n >= 3).then(|| {
            let se = (sse / (nf - 2.0) / self.sxx).sqrt();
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
}
