//! The Sobol' estimators on functions with known indices: Ishigami, Sobol's G-function and a
//! linear model of independent normals, with the bootstrap intervals' coverage over seeds.

use auger::analysis::sobol::{analyse, indices, Bootstrap, Design};
use statrs::distribution::{ContinuousCDF, Normal};

/// The outputs of `model` over a Saltelli design of `n` base rows, in design order.
fn run(design: &Design, model: &dyn Fn(&[f64]) -> f64) -> Vec<f64> {
    (0..design.runs())
        .map(|r| {
            let u: Vec<f64> = (0..design.factors).map(|f| design.unit(r, f)).collect();
            model(&u)
        })
        .collect()
}

fn design(n: u32, factors: usize, second_order: bool, seed: u32) -> Design {
    Design {
        base_rows: n,
        factors,
        second_order,
        seed,
    }
}

fn ishigami(u: &[f64]) -> f64 {
    use std::f64::consts::PI;
    let x: Vec<f64> = u.iter().map(|v| -PI + 2.0 * PI * v).collect();
    x[0].sin() + 7.0 * x[1].sin().powi(2) + 0.1 * x[2].powi(4) * x[0].sin()
}

const ISHIGAMI_S1: [f64; 3] = [0.3139, 0.4424, 0.0];
const ISHIGAMI_ST: [f64; 3] = [0.5576, 0.4424, 0.2437];

const BOOT: Bootstrap = Bootstrap {
    resamples: 1000,
    confidence: 0.95,
    seed: 11,
};

#[test]
fn ishigami_indices_are_within_their_intervals_and_0_02_of_the_analytic_values() {
    let d = design(1 << 13, 3, true, 5);
    let y = run(&d, &ishigami);
    let a = analyse(&y, 3, true, BOOT).unwrap();
    for i in 0..3 {
        for (name, e, truth) in [
            ("S1", a.s1[i], ISHIGAMI_S1[i]),
            ("ST", a.st[i], ISHIGAMI_ST[i]),
        ] {
            println!(
                "{name}[{i}] = {:.4} [{:.4}, {:.4}], analytic {truth}",
                e.value, e.ci[0], e.ci[1]
            );
            assert!((e.value - truth).abs() < 0.02, "{name}[{i}]");
            assert!(
                e.ci[0] <= e.value && e.value <= e.ci[1],
                "{name}[{i}] in its interval"
            );
            assert!(
                e.ci[0] <= truth + 0.005 && truth - 0.005 <= e.ci[1],
                "{name}[{i}] covers"
            );
        }
    }
    // x3 acts only through its interaction with x1: S13 = ST3, S12 = S23 = 0.
    let s2 = a.s2.unwrap();
    let s13 = s2[0][2].unwrap().value;
    let (s12, s23) = (s2[0][1].unwrap().value, s2[1][2].unwrap().value);
    println!("S12 = {s12:.4}, S13 = {s13:.4}, S23 = {s23:.4}");
    assert!((s13 - 0.2437).abs() < 0.03, "S13 = {s13}");
    assert!(s12.abs() < 0.03 && s23.abs() < 0.03);
    assert!(s2[2][0].is_none(), "only j < k");
}

#[test]
fn sobol_g_function_indices_match_the_analytic_ones() {
    let a = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0];
    let g = |u: &[f64]| -> f64 {
        u.iter()
            .zip(a)
            .map(|(x, ai)| ((4.0 * x - 2.0).abs() + ai) / (1.0 + ai))
            .product()
    };
    let vi: Vec<f64> = a
        .iter()
        .map(|ai| 1.0 / (3.0 * (1.0 + ai) * (1.0 + ai)))
        .collect();
    let v = vi.iter().map(|x| 1.0 + x).product::<f64>() - 1.0;
    let d = design(1 << 13, a.len(), false, 3);
    let est = indices(&run(&d, &g), a.len(), false).unwrap();
    for i in 0..a.len() {
        let s1 = vi[i] / v;
        let others: f64 = (0..a.len())
            .filter(|&j| j != i)
            .map(|j| 1.0 + vi[j])
            .product();
        let st = vi[i] * others / v;
        println!(
            "G a = {}: S1 {:.4} (analytic {s1:.4}), ST {:.4} ({st:.4})",
            a[i], est.s1[i], est.st[i]
        );
        assert!((est.s1[i] - s1).abs() < 0.02);
        assert!((est.st[i] - st).abs() < 0.02);
    }
}

#[test]
fn a_linear_model_of_independent_normals_has_s1_equal_st_equal_its_variance_share() {
    let coef = [1.0, 2.0, 0.5, 3.0];
    let sigma = [1.0, 0.5, 2.0, 0.2];
    let normals: Vec<Normal> = sigma
        .iter()
        .map(|&s| Normal::new(0.0, s).unwrap())
        .collect();
    let model = |u: &[f64]| -> f64 {
        u.iter()
            .zip(&normals)
            .zip(coef)
            .map(|((&x, n), c)| c * n.inverse_cdf(x))
            .sum()
    };
    let total: f64 = coef.iter().zip(sigma).map(|(a, s)| (a * s).powi(2)).sum();
    let d = design(1 << 12, 4, false, 9);
    let est = indices(&run(&d, &model), 4, false).unwrap();
    for i in 0..4 {
        let share = (coef[i] * sigma[i]).powi(2) / total;
        println!(
            "linear x{i}: S1 {:.4}, ST {:.4}, share {share:.4}",
            est.s1[i], est.st[i]
        );
        assert!((est.s1[i] - share).abs() < 0.02);
        assert!((est.st[i] - share).abs() < 0.02);
    }
}

/// 95 % intervals over 40 seeds cover the analytic Ishigami indices in 85–100 % of them.
#[test]
fn bootstrap_intervals_cover_near_their_nominal_rate() {
    let reps = 40;
    let mut covered = [[0u32; 3]; 2];
    for seed in 0..reps {
        let d = design(1 << 10, 3, false, 100 + seed);
        let y = run(&d, &ishigami);
        let boot = Bootstrap {
            resamples: 300,
            confidence: 0.95,
            seed: seed as u64,
        };
        let a = analyse(&y, 3, false, boot).unwrap();
        for i in 0..3 {
            for (k, (e, truth)) in [(a.s1[i], ISHIGAMI_S1[i]), (a.st[i], ISHIGAMI_ST[i])]
                .into_iter()
                .enumerate()
            {
                if e.ci[0] <= truth && truth <= e.ci[1] {
                    covered[k][i] += 1;
                }
            }
        }
    }
    println!(
        "coverage of S1 {:?}, ST {:?} out of {reps}",
        covered[0], covered[1]
    );
    for row in covered {
        for c in row {
            let rate = c as f64 / reps as f64;
            assert!((0.85..=1.0).contains(&rate), "coverage {rate}");
        }
    }
}

#[test]
fn the_same_seed_gives_the_same_intervals_and_estimates_are_not_clipped() {
    let d = design(64, 3, false, 1);
    let y = run(&d, &ishigami);
    let a = analyse(&y, 3, false, BOOT).unwrap();
    assert_eq!(a, analyse(&y, 3, false, BOOT).unwrap());
    // With 64 rows the estimate of x3's zero first-order index is noisy: it may be negative,
    // and is then reported so, with an interval that straddles zero.
    let s3 = a.s1[2];
    println!(
        "S1[2] at N = 64: {:.4} [{:.4}, {:.4}]",
        s3.value, s3.ci[0], s3.ci[1]
    );
    assert!(s3.ci[0] < 0.0, "the interval reaches below zero, unclipped");
}

mod common;

/// SALib's `analyze.sobol` on the same outputs gives the same S1, ST and S2 to 1e-9.
#[test]
fn the_estimators_agree_with_salib_to_1e_9() {
    for (second_order, n) in [(false, 1u32 << 10), (true, 1 << 9)] {
        let d = design(n, 3, second_order, 21);
        let y = run(&d, &ishigami);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("y.txt");
        let text: Vec<String> = y.iter().map(|v| format!("{v:.17e}")).collect();
        std::fs::write(&path, text.join("\n")).unwrap();
        let so = if second_order { "1" } else { "0" };
        let Some(salib) = common::python_reference(
            "the_estimators_agree_with_salib_to_1e_9",
            "salib_sobol.py",
            &[path.to_str().unwrap(), "3", so],
        ) else {
            return;
        };
        let ours = indices(&y, 3, second_order).unwrap();
        let theirs = |k: &str| -> Vec<f64> {
            salib[k]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        };
        for (name, a, b) in [
            ("S1", &ours.s1, theirs("S1")),
            ("ST", &ours.st, theirs("ST")),
        ] {
            for (x, y) in a.iter().zip(&b) {
                assert!((x - y).abs() < 1e-9, "{name}: auger {x} SALib {y}");
            }
            println!("second order {second_order}: {name} auger {a:?}, SALib {b:?}");
        }
        if second_order {
            let s2 = ours.s2.unwrap();
            for j in 0..3 {
                for k in j + 1..3 {
                    let theirs = salib["S2"][j][k].as_f64().unwrap();
                    assert!((s2[j][k] - theirs).abs() < 1e-9, "S2[{j}][{k}]");
                }
            }
        }
    }
}
