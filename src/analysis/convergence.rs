//! The time-step convergence study: the same rods at Δt, Δt/2, Δt/4, …, each observable's
//! ensemble mean and 95th percentile per step, the observed order of convergence, the Richardson
//! estimate of the error at the step used, and, from twin runs whose hardness differs by a few
//! f32 roundings, whether a rod's value is sensitive to its initial conditions (chaotic), where
//! the converged quantity is the distribution rather than the trajectory.

use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF};

use crate::analysis::stats::{quantile_sorted, MeanCi};
use crate::observe::{Observables, POINT_FIELDS, ROD_FIELDS};

/// Within this fraction of the finest step's mean (or its 95 % interval, if wider) the
/// ensemble mean at the step used counts as converged.
pub const RELATIVE_ALLOWANCE: f64 = 0.01;
/// An observable that at most this many of the finest step's rods have at all (the rest 0) is a
/// rare event: its mean's normal interval is then wrong (with one such rod of 32 its lower end
/// is negative and it covers far less than 95 %), and `rare_event_interval` replaces it.
pub const RARE_RODS: usize = 3;
/// A rod counts as chaotic in an observable when the twins part by at least this fraction of
/// what the step changes.
pub const CHAOTIC_SHARE: f64 = 0.5;

/// One observable of one case, over the steps.
#[derive(Clone, Debug, Serialize)]
pub struct ObservableConvergence {
    pub name: String,
    /// Per step, coarsest first: the ensemble mean with its 95 % interval, and the 95th
    /// percentile.
    pub mean: Vec<MeanCi>,
    pub p95: Vec<f64>,
    /// The mean at the step used less the mean at the finest, and what the criterion allows:
    /// max(1 % of the finest mean, the half-width of its interval; for a rare event, the reach
    /// of its exact interval on the change's side).
    pub change: f64,
    pub allowance: f64,
    pub converged: bool,
    /// The finest step's 95 % interval of the mean the criterion used, and whether it is
    /// `rare_event_interval`'s (else the normal interval of `mean`).
    pub reference_ci95: [f64; 2],
    pub rare_event: bool,
    /// The same change rod by rod, value(step used) − value(finest), as a mean with its 95 %
    /// interval: the ensemble's spread cancels, so this shows a bias the wide interval of a
    /// mean hides.
    pub paired_change: MeanCi,
    /// Whether the paired interval excludes zero and the change exceeds 1 % of the finest
    /// mean: a bias of the step used, resolved by the rods even where `converged` holds.
    pub step_bias: bool,
    /// log₂ of the ratio of successive changes of the mean, where the last three steps' means
    /// change monotonically; None otherwise (noise-dominated or not in the asymptotic range).
    pub observed_order: Option<f64>,
    /// The Richardson estimate of the mean's error at the step used, (m₀ − m₁)/(1 − 2⁻ᵖ),
    /// where an order was observed in (0.5, 6); None otherwise (`change` then bounds it).
    pub richardson_error: Option<f64>,
    /// The mean over rods of |value(twin) − value| at the step used, and of
    /// |value(step used) − value(finest)|.
    pub twin_spread: f64,
    pub step_spread: f64,
    /// Whether twins part by at least `CHAOTIC_SHARE` of the step's change: the rod's value is
    /// then not a converged quantity, the ensemble's distribution is.
    pub chaotic: bool,
}

/// One case's study.
#[derive(Clone, Debug, Serialize)]
pub struct CaseConvergence {
    pub label: String,
    pub rods: usize,
    /// Rods left out because they diverged at some step (their values are meaningless).
    pub diverged: usize,
    pub observables: Vec<ObservableConvergence>,
}

/// Every observable of `o` by name (rod-wide, then each point's as `name@y m`).
pub fn named_values(o: &Observables, measure_points_m: &[f64]) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = ROD_FIELDS
        .iter()
        .map(|(name, get)| (name.to_string(), get(o)))
        .collect();
    for (p, point) in o.points.iter().enumerate() {
        let y = measure_points_m.get(p).copied().unwrap_or(f64::NAN);
        for (name, get) in POINT_FIELDS.iter() {
            out.push((format!("{name}@{y}m"), get(point)));
        }
    }
    out
}

/// The study of one case from its rods' observables at each step (coarsest first, the same
/// rods in the same order) and at the coarsest step for the twins.
pub fn study(
    label: &str,
    levels: &[Vec<Observables>],
    twins: &[Observables],
    measure_points_m: &[f64],
) -> CaseConvergence {
    assert!(levels.len() >= 2, "a convergence study needs two steps");
    let rods = levels[0].len();
    let healthy: Vec<usize> = (0..rods)
        .filter(|&k| {
            levels.iter().all(|l| !l[k].diverged()) && twins.get(k).is_none_or(|t| !t.diverged())
        })
        .collect();
    let values = |o: &Observables| named_values(o, measure_points_m);
    let names: Vec<String> = levels[0]
        .first()
        .map(|o| values(o).into_iter().map(|(n, _)| n).collect())
        .unwrap_or_default();
    // table[level][rod][observable]
    let table: Vec<Vec<Vec<f64>>> = levels
        .iter()
        .map(|l| {
            healthy
                .iter()
                .map(|&k| values(&l[k]).into_iter().map(|(_, v)| v).collect())
                .collect()
        })
        .collect();
    let twin_table: Vec<Vec<f64>> = healthy
        .iter()
        .filter_map(|&k| twins.get(k))
        .map(|o| values(o).into_iter().map(|(_, v)| v).collect())
        .collect();
    let observables = names
        .iter()
        .enumerate()
        .map(|(j, name)| {
            let column =
                |level: &Vec<Vec<f64>>| -> Vec<f64> { level.iter().map(|r| r[j]).collect() };
            let per_level: Vec<Vec<f64>> = table.iter().map(column).collect();
            let twin: Vec<f64> = twin_table.iter().map(|r| r[j]).collect();
            observable(name, &per_level, &twin)
        })
        .collect();
    CaseConvergence {
        label: label.to_string(),
        rods,
        diverged: rods - healthy.len(),
        observables,
    }
}

/// One observable's study from its values per step (coarsest first) and its twins'.
fn observable(name: &str, per_level: &[Vec<f64>], twin: &[f64]) -> ObservableConvergence {
    let mean: Vec<MeanCi> = per_level.iter().map(|v| MeanCi::of(v)).collect();
    let p95 = per_level
        .iter()
        .map(|v| {
            let mut s = v.clone();
            s.sort_by(|a, b| a.total_cmp(b));
            if s.is_empty() {
                f64::NAN
            } else {
                quantile_sorted(&s, 0.95)
            }
        })
        .collect();
    let m: Vec<f64> = mean.iter().map(|c| c.mean).collect();
    let last = m.len() - 1;
    let change = m[0] - m[last];
    let rare = rare_event_interval(&per_level[last]);
    let reference_ci95 = rare.unwrap_or(mean[last].ci95);
    // How far the finest interval reaches on the side the change went.
    let reach = if rare.is_some() {
        if change > 0.0 {
            reference_ci95[1] - m[last]
        } else {
            m[last] - reference_ci95[0]
        }
    } else {
        0.5 * (reference_ci95[1] - reference_ci95[0])
    };
    let allowance =
        (RELATIVE_ALLOWANCE * m[last].abs()).max(if reach.is_finite() { reach } else { 0.0 });
    let converged = change.abs() <= allowance;
    let (observed_order, richardson_error) = order(&m);
    let spread = |a: &[f64], b: &[f64]| -> f64 {
        let n = a.len().min(b.len());
        if n == 0 {
            return 0.0;
        }
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<f64>() / n as f64
    };
    let step_spread = spread(&per_level[0], &per_level[last]);
    let differences: Vec<f64> = per_level[0]
        .iter()
        .zip(&per_level[last])
        .map(|(a, b)| a - b)
        .collect();
    let paired_change = MeanCi::of(&differences);
    let excludes_zero = paired_change.ci95[0] > 0.0 || paired_change.ci95[1] < 0.0;
    let step_bias = excludes_zero && change.abs() > RELATIVE_ALLOWANCE * m[last].abs();
    let twin_spread = spread(&per_level[0], twin);
    ObservableConvergence {
        name: name.to_string(),
        mean,
        p95,
        change,
        allowance,
        converged,
        reference_ci95,
        rare_event: rare.is_some(),
        paired_change,
        step_bias,
        observed_order,
        richardson_error,
        twin_spread,
        step_spread,
        chaotic: step_spread > 0.0 && twin_spread >= CHAOTIC_SHARE * step_spread,
    }
}

/// The 95 % interval of the mean of a non-negative observable that only 1 to `RARE_RODS` of the
/// rods have (impacts or contact at a point the rod seldom reaches): the exact Clopper–Pearson
/// interval of the share of rods that have it, times their mean value. None where the
/// observable is not rare (or negative anywhere, or no rod has it).
pub fn rare_event_interval(values: &[f64]) -> Option<[f64; 2]> {
    if values.len() < 2 || values.iter().any(|v| v.is_nan() || *v < 0.0) {
        return None;
    }
    let n = values.len();
    let k = values.iter().filter(|v| **v > 0.0).count();
    if k == 0 || k > RARE_RODS {
        return None;
    }
    let size = values.iter().sum::<f64>() / k as f64;
    let lower = Beta::new(k as f64, (n - k + 1) as f64)
        .ok()?
        .inverse_cdf(0.025);
    let upper = if k == n {
        1.0
    } else {
        Beta::new((k + 1) as f64, (n - k) as f64)
            .ok()?
            .inverse_cdf(0.975)
    };
    Some([lower * size, upper * size])
}

/// The observed order from the first three means (steps Δt, Δt/2, Δt/4) and the Richardson
/// estimate of the first one's error, where their changes shrink monotonically.
pub fn order(m: &[f64]) -> (Option<f64>, Option<f64>) {
    if m.len() < 3 {
        return (None, None);
    }
    let (d1, d2) = (m[0] - m[1], m[1] - m[2]);
    if d1 == 0.0 || d2 == 0.0 || d1.signum() != d2.signum() || d1.abs() <= d2.abs() {
        return (None, None);
    }
    let p = (d1 / d2).log2();
    let error = (p > 0.5 && p < 6.0).then(|| d1 / (1.0 - 2f64.powf(-p)));
    (Some(p), error)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rare_event_interval_is_clopper_pearsons_closed_forms() {
        // One rod of 32 with 3 events: Beta(1, 32)'s quantile is 1 − (1 − q)^(1/32).
        let mut one = vec![0.0; 32];
        one[7] = 3.0;
        let [lo, hi] = rare_event_interval(&one).expect("rare");
        let expected_lo = 3.0 * (1.0 - 0.975f64.powf(1.0 / 32.0));
        assert!(
            (lo - expected_lo).abs() < 1e-9 * expected_lo,
            "{lo} {expected_lo}"
        );
        // Its upper end, Beta(2, 31) at 0.975: by the binomial identity the x where
        // P(Binomial(32, x) ≥ 2) = 1 − (1 − x)³² − 32·x·(1 − x)³¹ = 0.975, solved by bisection.
        assert!((hi / 3.0 - 0.162_170_994_2).abs() < 1e-6, "{hi}");
        // Three of four rods: the upper end is Beta(4, 1)'s 0.975^(1/4), the lower Beta(3, 2)'s.
        let [lo, hi] = rare_event_interval(&[1.0, 0.0, 2.0, 3.0]).expect("rare");
        assert!((hi - 2.0 * 0.975f64.powf(0.25)).abs() < 1e-9, "{hi}");
        assert!(lo > 0.0 && lo < 2.0 * 0.75, "{lo}");
        // Not rare: four rods of 32, none, or a negative value.
        let mut four = vec![0.0; 32];
        four[..4].fill(1.0);
        assert!(rare_event_interval(&four).is_none());
        assert!(rare_event_interval(&[0.0; 32]).is_none());
        assert!(rare_event_interval(&[0.0, -1.0, 2.0]).is_none());
    }

    #[test]
    fn a_rare_events_change_is_judged_by_its_exact_interval() {
        // One rod of 32: 3 events at the coarse step, 1 at the finest. The normal interval's
        // half-width (0.0612) is under the change (0.0625); the exact one reaches 0.162.
        let mut coarse = vec![0.0; 32];
        coarse[7] = 3.0;
        let mut fine = vec![0.0; 32];
        fine[7] = 1.0;
        let o = observable("impacts@4m", &[coarse.clone(), fine.clone(), fine], &coarse);
        assert!(o.rare_event && o.converged, "{o:?}");
        assert!(
            (o.allowance - (0.162_170_994_2 - 1.0 / 32.0)).abs() < 1e-6,
            "{o:?}"
        );
        // Ten times the events is not within it.
        let mut far = vec![0.0; 32];
        far[7] = 10.0;
        let fine = {
            let mut v = vec![0.0; 32];
            v[7] = 1.0;
            v
        };
        let o = observable("impacts@4m", &[far.clone(), fine.clone(), fine], &far);
        assert!(o.rare_event && !o.converged, "{o:?}");
    }

    #[test]
    fn a_second_order_sequence_gives_order_two_and_its_exact_error() {
        // m(h) = 3 + 0.8·h², h = 1, 1/2, 1/4.
        let m: Vec<f64> = [1.0, 0.5, 0.25]
            .iter()
            .map(|h: &f64| 3.0 + 0.8 * h * h)
            .collect();
        let (p, e) = order(&m);
        assert!((p.unwrap() - 2.0).abs() < 1e-12);
        assert!((e.unwrap() - 0.8).abs() < 1e-12);
    }

    #[test]
    fn changes_that_grow_or_flip_have_no_order() {
        assert_eq!(order(&[1.0, 1.1, 1.0]), (None, None));
        assert_eq!(order(&[1.0, 1.01, 1.1]), (None, None));
    }

    #[test]
    fn twins_that_part_as_much_as_the_step_are_chaotic() {
        let coarse = vec![1.0, 2.0, 3.0, 4.0];
        let fine = vec![1.1, 1.9, 3.1, 3.9];
        let twin = vec![0.95, 2.06, 2.95, 4.05];
        let o = observable("x", &[coarse.clone(), fine.clone()], &twin);
        assert!(o.chaotic);
        let calm = observable("x", &[coarse.clone(), fine], &coarse);
        assert!(!calm.chaotic);
        assert!(calm.converged, "a 0 change within 1 %");
    }
}
