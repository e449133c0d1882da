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

/// Which law a depth–radius curve follows better.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// r = a·e^(b·y): convex (for a > 0), growing faster with depth.
    Exponential,
    /// r = r∞·(1 − e^(−y/ℓ)): concave, levelling off at r∞.
    Saturating,
    /// Their AICc within 2 of each other: the data do not choose.
    Indistinct,
}

impl Shape {
    pub fn name(self) -> &'static str {
        match self {
            Shape::Exponential => "exponential",
            Shape::Saturating => "saturating",
            Shape::Indistinct => "indistinct",
        }
    }
}

/// The exponential and the saturating law, each fitted by least squares on r itself (not ln r,
/// so that both are judged on the same residuals), compared by AICc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShapeFit {
    pub points: usize,
    /// r = a·e^(b·y).
    pub exponential_a_mm: f64,
    pub exponential_b_per_m: f64,
    pub exponential_sse_mm2: f64,
    pub exponential_aicc: f64,
    /// r = r∞·(1 − e^(−y/ℓ)) (r = 0 at the chuck, y = 0).
    pub saturating_r_inf_mm: f64,
    pub saturating_length_m: f64,
    pub saturating_sse_mm2: f64,
    pub saturating_aicc: f64,
    /// AICc(saturating) − AICc(exponential): positive favours the exponential.
    pub delta_aicc: f64,
    /// Exponential where Δ > 2, saturating where Δ < −2 (Burnham & Anderson's threshold of
    /// substantial support), indistinct between.
    pub shape: Shape,
}

/// The scale s and residual sum of squares of r ≈ s·g(y) for one fixed g: s = Σrg / Σg².
fn scaled(depth_m: &[f64], radius_mm: &[f64], g: &dyn Fn(f64) -> f64) -> (f64, f64) {
    let (rg, gg) = depth_m
        .iter()
        .zip(radius_mm)
        .fold((0.0, 0.0), |(rg, gg), (&y, &r)| {
            (rg + r * g(y), gg + g(y) * g(y))
        });
    let s = rg / gg;
    let sse = depth_m
        .iter()
        .zip(radius_mm)
        .map(|(&y, &r)| (r - s * g(y)).powi(2))
        .sum();
    (s, sse)
}

/// Minimises the profiled SSE(θ) of r ≈ s·g(θ, y) over θ ∈ [lo, hi]: a scan of 400 points, so
/// that the least-squares minimum is not a local one, then golden sections around the best.
/// Returns (θ, s, sse).
fn profile(
    depth_m: &[f64],
    radius_mm: &[f64],
    g: &dyn Fn(f64, f64) -> f64,
    lo: f64,
    hi: f64,
) -> (f64, f64, f64) {
    let sse = |t: f64| {
        let v = scaled(depth_m, radius_mm, &|y| g(t, y)).1;
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
    };
    const SCAN: usize = 400;
    let at = |k: usize| lo + (hi - lo) * k as f64 / SCAN as f64;
    let best = (0..=SCAN)
        .min_by(|&a, &b| sse(at(a)).total_cmp(&sse(at(b))))
        .expect("a scan");
    let (mut a, mut b) = (at(best.saturating_sub(1)), at((best + 1).min(SCAN)));
    let phi = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let (c, d) = (b - phi * (b - a), a + phi * (b - a));
        if sse(c) < sse(d) {
            b = d;
        } else {
            a = c;
        }
    }
    let t = 0.5 * (a + b);
    let (s, v) = scaled(depth_m, radius_mm, &|y| g(t, y));
    (t, s, v)
}

/// AICc of a least-squares fit of `k` parameters to `n` points (σ² counted as one more):
/// n·ln(SSE/n) + 2(k+1) + 2(k+1)(k+2)/(n−k−2). An exact fit is floored, not −∞.
pub fn aicc(sse: f64, n: usize, k: usize) -> f64 {
    let (n, p) = (n as f64, (k + 1) as f64);
    n * (sse.max(f64::MIN_POSITIVE) / n).ln() + 2.0 * p + 2.0 * p * (p + 1.0) / (n - p - 1.0)
}

/// Fits both laws to (depth, radius) and names the better by AICc; `None` with fewer than five
/// points (AICc of two parameters and σ² needs n > 4) or a depth not positive.
pub fn shape_fit(depth_m: &[f64], radius_mm: &[f64]) -> Option<ShapeFit> {
    let n = depth_m.len();
    let finite = radius_mm.iter().all(|r| r.is_finite());
    if n < 5 || n != radius_mm.len() || !finite || depth_m.iter().any(|&y| y.is_nan() || y <= 0.0) {
        return None;
    }
    let reach = depth_m.iter().copied().fold(0.0, f64::max);
    // b·y_max within ±20 covers every growth a 5-point curve can show; ℓ from 1 % to 100 times
    // the deepest point spans a step to a straight line through the chuck.
    let (b, a, exp_sse) = profile(
        depth_m,
        radius_mm,
        &|b, y| (b * y).exp(),
        -20.0 / reach,
        20.0 / reach,
    );
    let (ln_l, r_inf, sat_sse) = profile(
        depth_m,
        radius_mm,
        &|ln_l, y| 1.0 - (-y / ln_l.exp()).exp(),
        (0.01 * reach).ln(),
        (100.0 * reach).ln(),
    );
    let (exp_aicc, sat_aicc) = (aicc(exp_sse, n, 2), aicc(sat_sse, n, 2));
    let delta = sat_aicc - exp_aicc;
    let shape = if delta > 2.0 {
        Shape::Exponential
    } else if delta < -2.0 {
        Shape::Saturating
    } else {
        Shape::Indistinct
    };
    Some(ShapeFit {
        points: n,
        exponential_a_mm: a,
        exponential_b_per_m: b,
        exponential_sse_mm2: exp_sse,
        exponential_aicc: exp_aicc,
        saturating_r_inf_mm: r_inf,
        saturating_length_m: ln_l.exp(),
        saturating_sse_mm2: sat_sse,
        saturating_aicc: sat_aicc,
        delta_aicc: delta,
        shape,
    })
}

/// d²r/dy² of the least-squares parabola through (depth, radius) (mm/m²): positive for a convex
/// (exponential-like) curve, negative for a concave (saturating) one. NaN with fewer than three
/// distinct depths.
pub fn curvature(depth_m: &[f64], radius_mm: &[f64]) -> f64 {
    let n = depth_m.len() as f64;
    let mean = depth_m.iter().sum::<f64>() / n;
    let t: Vec<f64> = depth_m.iter().map(|y| y - mean).collect();
    let (t2, t3) = t
        .iter()
        .fold((0.0, 0.0), |(a, b), x| (a + x * x, b + x * x * x));
    // The monic quadratic orthogonal to 1 and t on these depths: its coefficient is the
    // parabola's y² coefficient.
    let p2: Vec<f64> = t.iter().map(|x| x * x - (t3 / t2) * x - t2 / n).collect();
    let pp: f64 = p2.iter().map(|p| p * p).sum();
    if pp.is_nan() || pp <= 1e-12 * t2 * t2 / n {
        return f64::NAN;
    }
    let rp: f64 = p2.iter().zip(radius_mm).map(|(p, r)| p * r).sum();
    2.0 * rp / pp
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEPTHS: [f64; 5] = [4.0, 8.0, 12.0, 16.0, 20.0];

    fn curve(f: impl Fn(f64) -> f64) -> Vec<f64> {
        DEPTHS.iter().map(|&y| f(y)).collect()
    }

    /// A fixed ±2 % ripple: noise that is not smooth in depth.
    fn rippled(v: Vec<f64>) -> Vec<f64> {
        let wiggle = [0.02, -0.015, 0.01, -0.02, 0.015];
        v.iter().zip(wiggle).map(|(r, w)| r * (1.0 + w)).collect()
    }

    #[test]
    fn a_saturating_curve_is_classified_saturating_with_its_parameters() {
        let r = curve(|y| 38.0 * (1.0 - (-y / 6.0).exp()));
        let s = shape_fit(&DEPTHS, &r).unwrap();
        assert_eq!(s.shape, Shape::Saturating, "{s:?}");
        assert!((s.saturating_r_inf_mm / 38.0 - 1.0).abs() < 1e-4, "{s:?}");
        assert!((s.saturating_length_m / 6.0 - 1.0).abs() < 1e-4, "{s:?}");
        assert!(curvature(&DEPTHS, &r) < 0.0);
        let noisy = shape_fit(&DEPTHS, &rippled(r)).unwrap();
        assert_eq!(noisy.shape, Shape::Saturating, "{noisy:?}");
    }

    #[test]
    fn an_exponential_curve_is_classified_exponential_with_its_parameters() {
        let r = curve(|y| 4.0 * (0.12 * y).exp());
        let s = shape_fit(&DEPTHS, &r).unwrap();
        assert_eq!(s.shape, Shape::Exponential, "{s:?}");
        assert!((s.exponential_a_mm / 4.0 - 1.0).abs() < 1e-4, "{s:?}");
        assert!((s.exponential_b_per_m / 0.12 - 1.0).abs() < 1e-4, "{s:?}");
        assert!(curvature(&DEPTHS, &r) > 0.0);
        let noisy = shape_fit(&DEPTHS, &rippled(r)).unwrap();
        assert_eq!(noisy.shape, Shape::Exponential, "{noisy:?}");
    }

    #[test]
    fn an_increasing_concave_sequence_is_not_exponential() {
        // The review's deterministic maximum radii at f = 4.65: increasing, so the log-linear
        // fit's b is positive, but concave.
        let r = [15.8, 27.5, 34.3, 36.1, 37.9];
        assert!(exponential_fit(&DEPTHS, &r).unwrap().b_per_m > 0.0);
        assert_eq!(shape_fit(&DEPTHS, &r).unwrap().shape, Shape::Saturating);
        assert!(curvature(&DEPTHS, &r) < 0.0);
    }

    #[test]
    fn curvature_is_the_parabolas_second_derivative() {
        // Exact on a parabola, at uneven depths too.
        let ys = [1.0, 2.5, 7.0, 11.0];
        let r: Vec<f64> = ys.iter().map(|y| 3.0 + 2.0 * y - 0.05 * y * y).collect();
        assert!((curvature(&ys, &r) + 0.1).abs() < 1e-12);
        // A straight line has none; two depths cannot show one.
        let line: Vec<f64> = ys.iter().map(|y| 1.0 + 0.5 * y).collect();
        assert!(curvature(&ys, &line).abs() < 1e-12);
        assert!(curvature(&[1.0, 2.0], &[1.0, 3.0]).is_nan());
    }

    #[test]
    fn aicc_counts_the_variance_as_a_parameter() {
        // n = 10, SSE = 10, k = 2 (three with σ²): 10·ln 1 + 6 + 24/6 = 10.
        assert!((aicc(10.0, 10, 2) - 10.0).abs() < 1e-12);
        assert!(shape_fit(&DEPTHS[..4], &[1.0, 2.0, 3.0, 4.0]).is_none());
    }
}
