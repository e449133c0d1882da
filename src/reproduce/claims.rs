//! The paper's qualitative claims, each judged on the intervals of the differences it rests on,
//! from the Monte Carlo ensembles (rods on common random numbers: rod k of every hardness and
//! spacing draws the same clearance and pick-load strength and sees the same pick loads, so
//! differences are paired rod by rod) and the field groups (hole i the same seam and coal in
//! every layout). A claim holds where every such interval lies on its side of zero, fails
//! where one lies on the other side, and is otherwise not resolved at the ensembles' size.

use super::field::FieldPrediction;
use super::results::*;
use crate::analysis::compare::{one_sample, paired, Difference, Method, Sign};
use crate::analysis::fit::{curvature, shape_fit, Shape};
use crate::analysis::spacing::{study, Spacing, SpacingCell};
use crate::analysis::stats::quantile_sorted;

pub(super) fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3}"))
        .collect::<Vec<_>>()
        .join(" / ")
}

/// The outcome of a claim that every difference of `d` is positive.
pub(super) fn all_positive(d: &[Difference]) -> Outcome {
    if d.iter().all(|x| x.sign() == Sign::Positive) {
        Outcome::Holds
    } else if d.iter().any(|x| x.sign() == Sign::Negative) {
        Outcome::Fails
    } else {
        Outcome::NotResolved
    }
}

/// Each difference as "what: +0.12 [+0.05, +0.19] mm (p = 0.003)", joined by `sep`.
pub(crate) fn listed(d: &[Difference], digits: usize, unit: &str, sep: &str) -> String {
    d.iter()
        .map(|x| {
            let p = x
                .p_value
                .map_or(String::new(), |p| format!(" (p = {})", p_text(p)));
            format!("{}: {} {unit}{p}", x.what, x.text(digits))
        })
        .collect::<Vec<_>>()
        .join(sep)
}

pub(crate) fn p_text(p: f64) -> String {
    if p < 1e-4 {
        "< 1e-4".into()
    } else {
        format!("{p:.4}")
    }
}

/// The outcome in words, with the differences that decide it: "not resolved at n = 12 rods
/// (f = 3.7 − f = 2.7 contains 0)".
fn said(outcome: Outcome, d: &[Difference], n: usize, of: &str) -> String {
    let which = |s: Sign| {
        d.iter()
            .filter(|x| x.sign() == s)
            .map(|x| x.what.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    };
    match outcome {
        Outcome::Holds => format!("holds at n = {n} {of}"),
        Outcome::Fails => format!("fails at n = {n} {of} ({} below 0)", which(Sign::Negative)),
        Outcome::NotResolved => format!(
            "not resolved at n = {n} {of} ({}: interval contains 0)",
            which(Sign::Unresolved)
        ),
    }
}

fn claim(
    text: &str,
    outcome: Outcome,
    method: String,
    (n, unit): (usize, &str),
    differences: Vec<Difference>,
    evidence: String,
) -> Claim {
    Claim {
        claim: text.into(),
        outcome,
        holds: outcome == Outcome::Holds,
        method,
        n,
        unit: unit.into(),
        differences,
        shape: None,
        shape_fits: vec![],
        evidence,
        verdict: None,
    }
}

/// Level k − level k + 1 of a per-rod value, paired rod by rod.
fn steps(levels: &[(String, Vec<f64>)]) -> Vec<Difference> {
    levels
        .windows(2)
        .map(|w| paired(&w[0].1, &w[1].1).named(format!("{} − {}", w[0].0, w[1].0)))
        .collect()
}

fn by_hardness(mc: &[Ensemble], value: impl Fn(&RodSample) -> f64) -> Vec<(String, Vec<f64>)> {
    mc.iter()
        .map(|e| {
            (
                format!("f = {}", e.hardness_f),
                e.rods.iter().map(&value).collect(),
            )
        })
        .collect()
}

const PAIRED: &str = "paired t over the rods (common random numbers across f), 95 %";

/// What the bootstrap and the recommended spacing need from the configuration.
pub(super) struct SpacingRule {
    pub radius_limit_mm: f64,
    pub target_probability: f64,
    /// What "no stabilizers needed" counts as in metres: the rod's length.
    pub none_m: f64,
}

pub(super) fn claims(
    det: &[Case],
    mc: &[Ensemble],
    spacing: &[SpacingResult],
    rule: &SpacingRule,
    field: &[FieldHoles],
    predictions: &[FieldPrediction],
    depths_m: &[f64],
) -> Vec<Claim> {
    let n = mc.iter().map(|e| e.rods.len()).min().unwrap_or(0);
    let mut c = vec![exponential(mc, depths_m, n)];
    // Point k − point 1 within each rod, at every f.
    let mut first: Vec<Difference> = vec![];
    for e in mc {
        for k in 1..depths_m.len() {
            let at = |j: usize| {
                e.rods
                    .iter()
                    .map(|r| r.max_radius_mm[j])
                    .collect::<Vec<_>>()
            };
            first.push(paired(&at(k), &at(0)).named(format!(
                "f = {}: point {} − point 1",
                e.hardness_f,
                k + 1
            )));
        }
    }
    let outcome = all_positive(&first);
    c.push(claim(
        "measure point 1 (4 m) has the smallest maximum radius",
        outcome,
        "paired t over the rods (each rod's points), 95 %".into(),
        (n, "mm"),
        first.clone(),
        said(outcome, &first, n, "rods per f"),
    ));
    let mean_r = by_hardness(mc, |r| {
        r.max_radius_mm.iter().sum::<f64>() / r.max_radius_mm.len() as f64
    });
    let means = |levels: &[(String, Vec<f64>)]| {
        let m: Vec<f64> = levels
            .iter()
            .map(|(_, v)| v.iter().sum::<f64>() / v.len() as f64)
            .collect();
        fmt(&m)
    };
    let d = steps(&mean_r);
    let outcome = all_positive(&d);
    c.push(claim(
        "the vibration radius falls with f (each rod's mean maximum radius over the points)",
        outcome,
        PAIRED.into(),
        (n, "mm"),
        d.clone(),
        format!(
            "{}; ensemble means {} mm at f = 4.65 / 3.7 / 2.7",
            said(outcome, &d, n, "rods per f"),
            means(&mean_r)
        ),
    ));
    let levels = by_hardness(mc, |r| r.peak_axial_velocity_mm_s);
    let d = steps(&levels);
    let outcome = all_positive(&d);
    let peaks: Vec<f64> = det.iter().map(|d| d.peak_axial_velocity_mm_s).collect();
    c.push(claim(
        "the peak axial vibration velocity falls with f",
        outcome,
        PAIRED.into(),
        (n, "mm/s"),
        d.clone(),
        format!(
            "{}; ensemble means {} mm/s, the deterministic rods {} mm/s",
            said(outcome, &d, n, "rods per f"),
            means(&levels),
            fmt(&peaks)
        ),
    ));
    let levels = by_hardness(mc, |r| r.axial_frequency_hz);
    let d = steps(&levels);
    let outcome = all_positive(&d);
    c.push(claim(
        "the axial vibration frequency falls with f",
        outcome,
        PAIRED.into(),
        (n, "Hz"),
        d.clone(),
        format!(
            "{}; ensemble means {} Hz",
            said(outcome, &d, n, "rods per f"),
            means(&levels)
        ),
    ));
    c.push(spacing_claim(spacing, rule));
    c.push(field_claim(field, predictions));
    c
}

/// "Grows exponentially with depth", judged against a saturating alternative. The criterion is
/// the sign of the curvature: d²r/dy² of each rod's least-squares parabola through its maximum
/// radii, with a one-sample t interval over the rods at each f (an exponential a·e^(b·y) is
/// convex, r∞·(1 − e^(−y/ℓ)) concave). AICc between the two laws fitted to the ensemble's mean
/// curve names the better law beside it. The claim holds where every f is convex and the
/// exponential law is preferred, fails where some f is resolved concave.
fn exponential(mc: &[Ensemble], depths_m: &[f64], n: usize) -> Claim {
    let mut curv = vec![];
    let mut fits = vec![];
    for e in mc {
        let per_rod: Vec<f64> = e
            .rods
            .iter()
            .map(|r| curvature(depths_m, &r.max_radius_mm))
            .collect();
        curv.push(one_sample(&per_rod).named(format!("curvature at f = {}", e.hardness_f)));
        let mean: Vec<f64> = e.max_radius_mm.iter().map(|s| s.mean).collect();
        if let Some(fit) = shape_fit(depths_m, &mean) {
            fits.push(ShapeAt {
                hardness_f: e.hardness_f,
                fit,
            });
        }
    }
    let aicc_says = |s: Shape| fits.len() == mc.len() && fits.iter().all(|f| f.fit.shape == s);
    let all = |s: Sign| curv.iter().all(|d| d.sign() == s);
    let outcome = if curv.iter().any(|d| d.sign() == Sign::Negative) {
        Outcome::Fails
    } else if all(Sign::Positive) && aicc_says(Shape::Exponential) {
        Outcome::Holds
    } else {
        Outcome::NotResolved
    };
    let shape = if all(Sign::Negative) && aicc_says(Shape::Saturating) {
        "saturating: concave at every f, and AICc prefers r∞·(1 − e^(−y/ℓ))".to_string()
    } else if all(Sign::Positive) && aicc_says(Shape::Exponential) {
        "exponential: convex at every f, and AICc prefers a·e^(b·y)".to_string()
    } else {
        let per_f = curv
            .iter()
            .zip(mc)
            .map(|(d, e)| {
                let bend = match d.sign() {
                    Sign::Positive => "convex",
                    Sign::Negative => "concave",
                    Sign::Unresolved => "curvature not resolved",
                };
                let law = fits
                    .iter()
                    .find(|f| f.hardness_f == e.hardness_f)
                    .map_or("no AICc", |f| f.fit.shape.name());
                format!("f = {}: {bend}, AICc {law}", e.hardness_f)
            })
            .collect::<Vec<_>>()
            .join("; ");
        format!("mixed ({per_f})")
    };
    let aicc = fits
        .iter()
        .map(|f| {
            format!(
                "f = {}: ΔAICc (saturating − exponential) {:+.1}, r∞ = {:.1} mm, ℓ = {:.1} m against b = {:.4} /m",
                f.hardness_f,
                f.fit.delta_aicc,
                f.fit.saturating_r_inf_mm,
                f.fit.saturating_length_m,
                f.fit.exponential_b_per_m
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let mut c = claim(
        "the maximum radius grows exponentially with depth",
        outcome,
        "the sign of each rod's least-squares curvature d²r/dy² (one-sample t over the rods, 95 %): convex for a·e^(b·y), concave for r∞·(1 − e^(−y/ℓ)); AICc of both laws fitted by least squares to the ensemble's mean curve (|Δ| > 2 decides)".into(),
        (n, "mm/m²"),
        curv.clone(),
        format!(
            "{}; the model's shape is {shape}; {aicc}",
            said(outcome, &curv, n, "rods per f")
        ),
    );
    c.shape = Some(shape);
    c.shape_fits = fits;
    c
}

/// The recommended spacing in metres for one hardness from the rods `rods` of each cell: the
/// exceedance rule of the spacing study (`analysis::spacing::study`); "no stabilizers needed"
/// counts as the rod's length, no qualifying spacing as 0.
fn recommended(s: &SpacingResult, rods: &[usize], rule: &SpacingRule) -> f64 {
    let cells = s
        .spacings_m
        .iter()
        .zip(&s.max_radius_any_mm)
        .map(|(&spacing_m, radii)| SpacingCell {
            spacing_m,
            exceeding: rods
                .iter()
                .filter(|&&k| crate::observe::exceeds(false, radii[k], rule.radius_limit_mm))
                .count() as u64,
            counted: rods.len() as u64,
            mean_max_radius_mm: vec![],
        })
        .collect();
    let st = study(
        None,
        Default::default(),
        cells,
        rule.radius_limit_mm,
        rule.target_probability,
        1.0,
        &[],
    );
    match st.recommended_spacing_m {
        Some(Spacing::Metres(m)) => m,
        Some(Spacing::None) => rule.none_m,
        None => 0.0,
    }
}

const BOOTSTRAP_REPLICATES: u32 = 2000;
const BOOTSTRAP_SEED: u64 = 0x5eed_5ac1;

/// "The recommended spacing widens as f falls": the differences of the recommended spacing
/// between hardnesses, with percentile-bootstrap intervals (the rods resampled jointly across
/// every cell, since rod k of each shares its random numbers). It holds where f = 2.7's is
/// wider than f = 4.65's in the interval's sense and no step is resolved narrower; it fails
/// where a step is resolved narrower or f = 2.7's is resolved no wider (the interval at or
/// below 0).
fn spacing_claim(spacing: &[SpacingResult], rule: &SpacingRule) -> Claim {
    let text =
        "the recommended spacing widens as f falls (never narrower, wider at 2.7 than at 4.65)";
    let n = spacing
        .iter()
        .flat_map(|s| s.max_radius_any_mm.iter().map(Vec::len))
        .min()
        .unwrap_or(0);
    if spacing.len() < 2 || n < 2 {
        return claim(
            text,
            Outcome::NotResolved,
            "percentile bootstrap".into(),
            (n, "m"),
            vec![],
            "fewer than two hardnesses or rods".into(),
        );
    }
    let all: Vec<usize> = (0..n).collect();
    let point: Vec<f64> = spacing.iter().map(|s| recommended(s, &all, rule)).collect();
    let last = spacing.len() - 1;
    let pairs: Vec<(usize, usize)> = (0..last).map(|k| (k + 1, k)).chain([(last, 0)]).collect();
    let mut replicates: Vec<Vec<f64>> = vec![vec![]; pairs.len()];
    for b in 0..BOOTSTRAP_REPLICATES {
        let rods: Vec<usize> = (0..n as u32)
            .map(|k| {
                let w = crate::rng::block(BOOTSTRAP_SEED, b, crate::rng::stream::BOOTSTRAP, k);
                ((crate::rng::unit_f64(w) * n as f64) as usize).min(n - 1)
            })
            .collect();
        let rec: Vec<f64> = spacing
            .iter()
            .map(|s| recommended(s, &rods, rule))
            .collect();
        for (j, &(a, b)) in pairs.iter().enumerate() {
            replicates[j].push(rec[a] - rec[b]);
        }
    }
    let d: Vec<Difference> = pairs
        .iter()
        .zip(replicates)
        .map(|(&(a, b), mut r)| {
            r.sort_by(f64::total_cmp);
            Difference {
                what: format!(
                    "f = {} − f = {}",
                    spacing[a].hardness_f, spacing[b].hardness_f
                ),
                estimate: point[a] - point[b],
                ci95: [quantile_sorted(&r, 0.025), quantile_sorted(&r, 0.975)],
                p_value: None,
                n,
                df: None,
                method: Method::Bootstrap,
            }
        })
        .collect();
    let (step, total) = d.split_at(d.len() - 1);
    let total = &total[0];
    let outcome = if step.iter().any(|x| x.ci95[1] < 0.0) || total.ci95[1] <= 0.0 {
        Outcome::Fails
    } else if total.sign() == Sign::Positive {
        Outcome::Holds
    } else {
        Outcome::NotResolved
    };
    let word = match outcome {
        Outcome::Holds => format!("holds at n = {n} rods per cell"),
        Outcome::Fails => format!(
            "fails at n = {n} rods per cell (a step resolved narrower, or f = 2.7 resolved no wider)"
        ),
        Outcome::NotResolved => format!(
            "not resolved at n = {n} rods per cell ({}: interval contains 0)",
            total.what
        ),
    };
    claim(
        text,
        outcome,
        format!(
            "percentile bootstrap of the recommended spacing's differences, {BOOTSTRAP_REPLICATES} resamples of the rods, jointly across the cells (common random numbers), 95 %; \"no stabilizers needed\" counts as the rod's {} m, no qualifying spacing as 0",
            rule.none_m
        ),
        (n, "m"),
        d.clone(),
        format!(
            "{word}; recommended {} m at f = {}",
            fmt(&point),
            spacing
                .iter()
                .map(|s| s.hardness_f.to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    )
}

/// "The field depth falls as the spacing widens": each step's depth difference (narrower −
/// wider layout), paired hole by hole. A hole still in the seam has only a lower bound, so a
/// step whose wider layout has one cannot hold, and one whose narrower layout has one cannot
/// fail, on that interval alone: such a step is not resolved.
fn field_claim(field: &[FieldHoles], predictions: &[FieldPrediction]) -> Claim {
    let name = |s: Option<f64>| s.map_or("none".into(), |v| format!("{v} m"));
    let mut d = vec![];
    let mut censored_side = vec![];
    for w in field.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        let pairs: Vec<(f64, f64)> = a
            .depth_m
            .iter()
            .zip(&b.depth_m)
            .filter_map(|(x, y)| Some(((*x)?, (*y)?)))
            .collect();
        let (x, y): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        let count = |h: &FieldHoles| h.still_in_seam.iter().filter(|&&s| s).count();
        censored_side.push((count(a), count(b)));
        d.push(paired(&x, &y).named(format!(
            "every {} − {}",
            name(a.spacing_m),
            name(b.spacing_m)
        )));
    }
    let effective: Vec<Sign> = d
        .iter()
        .zip(&censored_side)
        .map(|(x, &(ca, cb))| match x.sign() {
            Sign::Positive if cb > 0 => Sign::Unresolved,
            Sign::Negative if ca > 0 => Sign::Unresolved,
            s => s,
        })
        .collect();
    let outcome = if effective.iter().all(|&s| s == Sign::Positive) {
        Outcome::Holds
    } else if effective.contains(&Sign::Negative) {
        Outcome::Fails
    } else {
        Outcome::NotResolved
    };
    let n = d.iter().map(|x| x.n).min().unwrap_or(0);
    let word = match outcome {
        Outcome::Holds => format!("holds at n = {n} holes"),
        Outcome::Fails => format!("fails at n = {n} holes"),
        Outcome::NotResolved => format!("not resolved at n = {n} holes"),
    };
    let depth: Vec<f64> = predictions.iter().map(|g| g.depth_m.mean).collect();
    claim(
        "the field depth falls as the stabilizer spacing widens (4, 6, 8 m, none)",
        outcome,
        "paired t over the holes (hole i the same seam, coal and pick loads in every layout), 95 %; a step with holes still in the seam on the side its sign rests on is not resolved".into(),
        (n, "m"),
        d.clone(),
        format!(
            "{word}; depths {} m (drill-ahead means; holes still in the seam: {})",
            fmt(&depth),
            field
                .iter()
                .map(|g| g.still_in_seam.iter().filter(|&&s| s).count().to_string())
                .collect::<Vec<_>>()
                .join(" / ")
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stats::summarise;

    fn ensemble(f: f64, rods: Vec<RodSample>) -> Ensemble {
        let points = rods[0].max_radius_mm.len();
        Ensemble {
            hardness_f: f,
            instances: rods.len(),
            peak_axial_velocity_mm_s: summarise(
                &rods
                    .iter()
                    .map(|r| r.peak_axial_velocity_mm_s)
                    .collect::<Vec<_>>(),
            ),
            axial_frequency_hz: Default::default(),
            max_radius_mm: (0..points)
                .map(|k| summarise(&rods.iter().map(|r| r.max_radius_mm[k]).collect::<Vec<_>>()))
                .collect(),
            fit_b_per_m: None,
            fit_b_ci95: None,
            rods,
        }
    }

    const DEPTHS: [f64; 5] = [4.0, 8.0, 12.0, 16.0, 20.0];

    /// Rods whose radii follow `law` with a rod-to-rod scale spread of ±4 %, and whose peak is
    /// `peak` plus a rod noise shared across hardnesses (common random numbers).
    fn rods(law: impl Fn(f64) -> f64, peak: f64) -> Vec<RodSample> {
        (0..12)
            .map(|k| {
                let u = (k as f64 * 0.618_034).fract() - 0.5;
                RodSample {
                    peak_axial_velocity_mm_s: peak + 2.0 * u,
                    axial_frequency_hz: 11.0,
                    max_radius_mm: DEPTHS.iter().map(|&y| law(y) * (1.0 + 0.08 * u)).collect(),
                }
            })
            .collect()
    }

    #[test]
    fn a_saturating_ensemble_fails_the_exponential_claim_and_an_exponential_one_holds() {
        let sat = |y: f64| 38.0 * (1.0 - (-y / 6.0).exp());
        let mc: Vec<Ensemble> = [4.65, 3.7]
            .iter()
            .map(|&f| ensemble(f, rods(sat, 5.0)))
            .collect();
        let c = exponential(&mc, &DEPTHS, 12);
        assert_eq!(c.outcome, Outcome::Fails, "{}", c.evidence);
        assert!(c.shape.as_deref().unwrap().starts_with("saturating"));
        assert!(!c.holds);
        let exp = |y: f64| 4.0 * (0.1 * y).exp();
        let mc: Vec<Ensemble> = [4.65, 3.7]
            .iter()
            .map(|&f| ensemble(f, rods(exp, 5.0)))
            .collect();
        let c = exponential(&mc, &DEPTHS, 12);
        assert_eq!(c.outcome, Outcome::Holds, "{}", c.evidence);
        assert!(c.shape.as_deref().unwrap().starts_with("exponential"));
        assert!(c.holds);
    }

    #[test]
    fn an_order_holds_only_where_every_step_is_resolved() {
        // Peaks 6 / 5 / 4.99 mm/s under a rod noise of ±1 mm/s shared across f: pairing
        // resolves the first step, but not the second's 0.01 mm/s...
        let flat = |_: f64| 20.0;
        let mc: Vec<Ensemble> = [(4.65, 6.0), (3.7, 5.0), (2.7, 4.99)]
            .iter()
            .map(|&(f, p)| ensemble(f, rods(flat, p)))
            .collect();
        let d = steps(&by_hardness(&mc, |r| r.peak_axial_velocity_mm_s));
        assert_eq!(d[0].sign(), Sign::Positive);
        // ...whose paired differences are all exactly 0.01: resolved, but a smaller step with
        // noise is not.
        assert_eq!(all_positive(&d), Outcome::Holds);
        let mut noisy = mc.clone();
        for (k, r) in noisy[2].rods.iter_mut().enumerate() {
            r.peak_axial_velocity_mm_s += if k % 2 == 0 { 0.3 } else { -0.3 };
        }
        let d = steps(&by_hardness(&noisy, |r| r.peak_axial_velocity_mm_s));
        assert_eq!(all_positive(&d), Outcome::NotResolved);
        let text = said(Outcome::NotResolved, &d, 12, "rods per f");
        assert!(text.starts_with("not resolved at n = 12"), "{text}");
        assert!(text.contains("f = 3.7 − f = 2.7"), "{text}");
        // A step resolved the other way fails the order.
        let mut rising = mc;
        for r in &mut rising[2].rods {
            r.peak_axial_velocity_mm_s += 1.0;
        }
        let d = steps(&by_hardness(&rising, |r| r.peak_axial_velocity_mm_s));
        assert_eq!(all_positive(&d), Outcome::Fails);
    }

    fn spacing_result(f: f64, radii: Vec<Vec<f64>>) -> SpacingResult {
        SpacingResult {
            hardness_f: f,
            spacings_m: vec![Some(4.0), Some(8.0), Some(12.0), None],
            exceedance_probability: vec![],
            exceedance_ci95: vec![],
            recommended_spacing_m: None,
            jump_rule_spacing_m: None,
            max_radius_any_mm: radii,
        }
    }

    #[test]
    fn the_spacing_claim_resolves_a_clear_widening_and_not_a_coin_toss() {
        let rule = SpacingRule {
            radius_limit_mm: 25.0,
            target_probability: 0.1,
            none_m: 48.2,
        };
        let (ok, over) = (vec![20.0; 16], vec![30.0; 16]);
        // Every rod passes at 4 m for f = 4.65, at 12 m for f = 2.7.
        let hard = spacing_result(
            4.65,
            vec![ok.clone(), over.clone(), over.clone(), over.clone()],
        );
        let soft = spacing_result(2.7, vec![ok.clone(), ok.clone(), ok.clone(), over.clone()]);
        let c = spacing_claim(&[hard.clone(), soft], &rule);
        assert_eq!(c.outcome, Outcome::Holds, "{}", c.evidence);
        assert_eq!(c.differences.last().unwrap().estimate, 8.0);
        // Half the soft rods over the limit at 8 and 12 m: the recommendation is 4 m either
        // way on the full sample, and a resample cannot tell them apart.
        let half: Vec<f64> = (0..16)
            .map(|k| if k % 2 == 0 { 20.0 } else { 30.0 })
            .collect();
        let soft = spacing_result(2.7, vec![ok.clone(), half.clone(), half, over.clone()]);
        let c = spacing_claim(&[hard.clone(), soft], &rule);
        assert_eq!(c.outcome, Outcome::Fails, "{}", c.evidence);
        // One soft rod in 16 over at 8 m: p = 1/16 is under the target, but resamples with
        // two or more such rods are over it: wider in most resamples, not in 97.5 %.
        let one: Vec<f64> = (0..16).map(|k| if k == 3 { 30.0 } else { 20.0 }).collect();
        let soft = spacing_result(2.7, vec![ok, one, over.clone(), over]);
        let c = spacing_claim(&[hard, soft], &rule);
        assert_eq!(c.outcome, Outcome::NotResolved, "{}", c.evidence);
    }

    #[test]
    fn a_field_step_with_holes_still_in_the_seam_is_not_resolved_on_its_side() {
        let holes = |spacing: Option<f64>, depth: &[f64], censored: bool| FieldHoles {
            spacing_m: spacing,
            depth_m: depth.iter().map(|&d| Some(d)).collect(),
            still_in_seam: vec![censored; depth.len()],
        };
        let deep = [30.0, 31.0, 29.5, 30.5];
        let shallow = [27.0, 27.5, 26.0, 27.2];
        let c = field_claim(
            &[holes(Some(4.0), &deep, false), holes(None, &shallow, false)],
            &[],
        );
        assert_eq!(c.outcome, Outcome::Holds, "{}", c.evidence);
        // The wider layout's holes only lower bounds: deeper might be true, not shown.
        let c = field_claim(
            &[holes(Some(4.0), &deep, false), holes(None, &shallow, true)],
            &[],
        );
        assert_eq!(c.outcome, Outcome::NotResolved, "{}", c.evidence);
        let c = field_claim(
            &[holes(Some(4.0), &shallow, false), holes(None, &deep, false)],
            &[],
        );
        assert_eq!(c.outcome, Outcome::Fails, "{}", c.evidence);
    }
}
