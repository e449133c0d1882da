//! The buckling loads (`model::buckling`) against their closed forms, evaluated here from the
//! raw inputs, and the discretised rod against those formulas: the linear buckling eigenproblem
//! K·φ = P·G·φ of the project's own lateral beam (`RodMatrices`) and geometric stiffness, for
//! a clamped–pinned span (Euler), an own-assembled pinned–pinned one, and long rods on the
//! gravity "pendulum" foundation q/c (Dawson–Paslay).

// Dense linear algebra by index, as the formulas read.
#![allow(clippy::needless_range_loop)]

use auger::low_level::integrate::eigen::symmetric_eigenvalues;
use auger::model::buckling::{Buckling, CriticalLoads, SpanState, State, CLAMPED_PINNED};
use auger::model::rod::{beam_element, geometric_element, RodMatrices};
use auger::Params;

/// The first root of tan x = x above π (the clamped–pinned column's β·L), by bisection on
/// sin x − x·cos x, which changes sign once in (π, 3π/2).
fn clamped_pinned_root() -> f64 {
    let f = |x: f64| x.sin() - x * x.cos();
    let (mut lo, mut hi) = (
        std::f64::consts::PI + 1e-9,
        1.5 * std::f64::consts::PI - 1e-9,
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The rod of Table 1 as the formulas see it, from the raw numbers: (EI, q, c) with E from G
/// and ν = 0.3, I = I_p/2, q the weight per metre of tube (ρ·A) and flight.
fn raw(shear_pa: f64) -> (f64, f64, f64) {
    let e = 2.0 * shear_pa * 1.3;
    let i = 0.5 * 1.884e-5;
    let q = (7801.0 * 4.495e-3 + 30.0) * 9.81;
    (e * i, q, 0.05)
}

/// The smallest positive P of K·φ = P·G·φ (K positive definite, G semi-definite): with
/// K = L·Lᵀ, the largest eigenvalue μ of L⁻¹·G·L⁻ᵀ is 1/P.
fn critical_load(k: &[Vec<f64>], g: &[Vec<f64>]) -> f64 {
    let n = k.len();
    let mut l = vec![vec![0.0; n]; n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = k[i][j] - (0..j).map(|m| l[i][m] * l[j][m]).sum::<f64>();
            if i == j {
                assert!(s > 0.0, "K is not positive definite");
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    // X = L⁻¹·G (forward substitution per column), then A = X·L⁻ᵀ, i.e. Aᵀ = L⁻¹·Xᵀ.
    let forward = |b: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0; n];
        for i in 0..n {
            y[i] = (b[i] - (0..i).map(|m| l[i][m] * y[m]).sum::<f64>()) / l[i][i];
        }
        y
    };
    let columns: Vec<Vec<f64>> = (0..n)
        .map(|j| forward(&(0..n).map(|i| g[i][j]).collect::<Vec<_>>()))
        .collect();
    // columns[j][i] = X[i][j]; row i of X is then (columns[·][i]).
    let rows_of_a: Vec<Vec<f64>> = (0..n)
        .map(|i| forward(&(0..n).map(|j| columns[j][i]).collect::<Vec<_>>()))
        .collect();
    let mut a = rows_of_a;
    // Symmetrise the rounding.
    for i in 0..n {
        for j in 0..i {
            let m = 0.5 * (a[i][j] + a[j][i]);
            a[i][j] = m;
            a[j][i] = m;
        }
    }
    let mu = symmetric_eigenvalues(a)
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(mu > 0.0, "no compressive buckling mode");
    1.0 / mu
}

/// The project's lateral beam of rod `p` (clamped chuck, the face's lateral spring at the bit,
/// its rotational restraint), with a foundation of `foundation` N/m² lumped on each rod node's
/// w (Δl per node), and its geometric stiffness under a uniform unit compression.
fn project_beam(p: &Params, foundation: impl Fn(f64) -> f64) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let rod = RodMatrices::new(p);
    let mut k = rod.lateral.stiffness.clone();
    let dl = p.cell_length_m();
    for i in 0..rod.nodes - 1 {
        k.add(2 * i, 2 * i, foundation(rod.node_y[i]) * dl);
    }
    let g = rod.lateral_geometric_stiffness(&vec![1.0; rod.nodes]);
    (k.to_dense(), g.to_dense())
}

/// A pinned–pinned beam of length `length` in `elements` Hermite elements, assembled here from
/// the element matrices (w = 0 at both ends, the end rotations free), on a lumped foundation.
fn pinned_pinned(
    ei: f64,
    length: f64,
    elements: usize,
    foundation: f64,
) -> (Vec<Vec<f64>>, Vec<Vec<f64>>) {
    let h = length / elements as f64;
    let full = 2 * (elements + 1);
    let mut k = vec![vec![0.0; full]; full];
    let mut g = vec![vec![0.0; full]; full];
    let (ke, ge) = (beam_element(ei, h), geometric_element(1.0, h));
    for e in 0..elements {
        for a in 0..4 {
            for b in 0..4 {
                k[2 * e + a][2 * e + b] += ke[a][b];
                g[2 * e + a][2 * e + b] += ge[a][b];
            }
        }
    }
    for node in 1..elements {
        k[2 * node][2 * node] += foundation * h;
    }
    // Drop the two end deflections (w of node 0 and of the last node).
    let keep: Vec<usize> = (0..full).filter(|&d| d != 0 && d != full - 2).collect();
    let pick = |m: &[Vec<f64>]| -> Vec<Vec<f64>> {
        keep.iter()
            .map(|&i| keep.iter().map(|&j| m[i][j]).collect())
            .collect()
    };
    (pick(&k), pick(&g))
}

fn as_printed() -> Params {
    Params::preset("as-printed").unwrap()
}

#[test]
fn the_loads_are_their_closed_forms_for_the_papers_rod() {
    for (p, shear, sinusoidal_kn, helical_kn) in [
        (Params::paper(), 79.6e9, 316.0, 446.0),
        (as_printed(), 7.96e9, 99.8, 141.0),
    ] {
        let (ei, q, c) = raw(shear);
        let loads = CriticalLoads::of(&p);
        let dp = 2.0 * (ei * q / c).sqrt();
        let helical = 2.0 * 2f64.sqrt() * (ei * q / c).sqrt();
        println!(
            "G = {shear:e}: F_s {:.1} kN (formula {:.1}), F_hel {:.1} kN (formula {:.1}), half-wave {:.2} m",
            1e-3 * loads.sinusoidal_n,
            1e-3 * dp,
            1e-3 * loads.helical_n,
            1e-3 * helical,
            loads.sinusoidal_half_wave_m
        );
        assert!((loads.sinusoidal_n / dp - 1.0).abs() < 1e-9);
        assert!((loads.helical_n / helical - 1.0).abs() < 1e-9);
        // The review's magnitudes, to their printed digits (0.3 %).
        assert!((1e-3 * loads.sinusoidal_n / sinusoidal_kn - 1.0).abs() < 0.003);
        assert!((1e-3 * loads.helical_n / helical_kn - 1.0).abs() < 0.003);
        let half_wave = std::f64::consts::PI * (ei * c / q).powf(0.25);
        assert!((loads.sinusoidal_half_wave_m / half_wave - 1.0).abs() < 1e-9);
        assert_eq!(loads.free_span_m, None);
        assert_eq!(loads.free_span_euler_n, None);
    }
}

#[test]
fn an_inclined_hole_presses_with_the_weights_part_across_it() {
    // θ from vertical: a seam rising 8° is a hole inclined 82°, sin θ = cos 8°.
    let mut p = Params::paper();
    p.incline_deg = 8.0;
    let (ei, q, c) = raw(79.6e9);
    let dp = 2.0 * (ei * q * 82f64.to_radians().sin() / c).sqrt();
    assert!((CriticalLoads::of(&p).sinusoidal_n / dp - 1.0).abs() < 1e-9);
    // The rod's weight along the rising hole adds to the compression towards the chuck.
    p.hole_depth_m = Some(40.0);
    let b = Buckling::of(&p, 100e3);
    let along = q * 8f64.to_radians().sin();
    assert!((b.hole_load_n - (100e3 + along * 40.0)).abs() < 1e-6);
    assert!((b.free_span_load_n.unwrap() - (100e3 + along * 48.2)).abs() < 1e-6);
    // Falling, the bit's end is the most compressed in the hole, the mouth's in the span.
    p.incline_deg = -8.0;
    let b = Buckling::of(&p, 100e3);
    assert!((b.hole_load_n - 100e3).abs() < 1e-6);
    assert!((b.free_span_load_n.unwrap() - (100e3 - along * 40.0)).abs() < 1e-6);
}

#[test]
fn the_free_spans_euler_load_is_the_clamped_pinned_columns() {
    let root = clamped_pinned_root();
    assert!((root * root / CLAMPED_PINNED - 1.0).abs() < 1e-9, "{root}");
    let mut p = as_printed();
    p.hole_depth_m = Some(40.0);
    let loads = CriticalLoads::of(&p);
    let (ei, _, _) = raw(7.96e9);
    let span = 48.2 - 40.0;
    let euler = root * root * ei / (span * span);
    assert!((loads.free_span_m.unwrap() - span).abs() < 1e-9);
    assert!((loads.free_span_euler_n.unwrap() / euler - 1.0).abs() < 1e-9);
    // Between the pinned–pinned and clamped–pinned spans' 29 and 59 kN.
    let pinned = std::f64::consts::PI.powi(2) * ei / (span * span);
    println!(
        "8.2 m span, printed EI: pinned–pinned {:.1} kN, clamped–pinned {:.1} kN",
        1e-3 * pinned,
        1e-3 * euler
    );
    assert!((28.0e3..29.5e3).contains(&pinned));
    assert!((58.0e3..59.0e3).contains(&euler));
}

#[test]
fn the_state_follows_the_load() {
    let mut p = as_printed();
    let loads = CriticalLoads::of(&p);
    assert_eq!(
        Buckling::of(&p, 0.99 * loads.sinusoidal_n).state,
        State::Straight
    );
    assert_eq!(
        Buckling::of(&p, 1.01 * loads.sinusoidal_n).state,
        State::Sinusoidal
    );
    assert_eq!(
        Buckling::of(&p, 1.01 * loads.helical_n).state,
        State::Helical
    );
    assert!(Buckling::of(&p, 0.99 * loads.sinusoidal_n)
        .warnings()
        .is_empty());
    let w = Buckling::of(&p, 1.01 * loads.sinusoidal_n).warnings();
    assert!(
        w.len() == 1 && w[0].contains("sinusoidal (Dawson–Paslay)"),
        "{w:?}"
    );
    assert_eq!(Buckling::of(&p, 1.0).free_span_state, None);
    p.hole_depth_m = Some(40.0);
    let euler = CriticalLoads::of(&p).free_span_euler_n.unwrap();
    let b = Buckling::of(&p, 1.01 * euler);
    assert_eq!(b.free_span_state, Some(SpanState::Buckled));
    assert_eq!(b.state, State::Straight);
    assert!(
        b.warnings()[0].contains("outside the hole"),
        "{:?}",
        b.warnings()
    );
    assert_eq!(
        Buckling::of(&p, 0.99 * euler).free_span_state,
        Some(SpanState::Straight)
    );
}

/// The project's beam (clamped at the chuck, the face's stiff spring pinning the bit) of an
/// 8.2 m span buckles at the clamped–pinned Euler load, and an own-assembled pinned–pinned one
/// at π²EI/L²; a √2 or a wrong end condition (pinned–pinned against clamped–pinned: a factor
/// 2.05) fails the 0.5 % tolerance by far.
#[test]
fn the_discretised_span_buckles_at_the_euler_load() {
    let mut p = as_printed();
    p.length_m = 8.2;
    p.measure_points_m = vec![4.0];
    let ei = p.bending_stiffness_n_m2();
    let (k, g) = project_beam(&p, |_| 0.0);
    let fe = critical_load(&k, &g);
    let root = clamped_pinned_root();
    let formula = root * root * ei / (8.2 * 8.2);
    println!(
        "clamped–pinned 8.2 m, 40 cells: FE {:.3} kN, formula {:.3} kN, ratio {:.5}",
        1e-3 * fe,
        1e-3 * formula,
        fe / formula
    );
    assert!((fe / formula - 1.0).abs() < 0.005);
    let (k, g) = pinned_pinned(ei, 8.2, 40, 0.0);
    let fe = critical_load(&k, &g);
    let formula = std::f64::consts::PI.powi(2) * ei / (8.2 * 8.2);
    println!(
        "pinned–pinned 8.2 m, 40 elements: FE {:.3} kN, formula {:.3} kN, ratio {:.5}",
        1e-3 * fe,
        1e-3 * formula,
        fe / formula
    );
    assert!((fe / formula - 1.0).abs() < 0.005);
}

/// A long rod on the pendulum foundation k = q/c buckles at the Dawson–Paslay load 2·√(EI·k):
/// the project's beam of 150 m (13.6 steel half-waves) within 1 %, its finite length's integer
/// half-waves raising it a little; and an own-assembled pinned–pinned rod at the finite rod's
/// exact load min over m of EI·(mπ/L)² + k·(L/mπ)², within 0.2 %. The paper's 48.2 m rod is
/// printed beside them.
#[test]
fn a_long_rod_on_the_pendulum_foundation_buckles_at_the_dawson_paslay_load() {
    for preset in ["paper", "as-printed"] {
        let mut p = Params::preset(preset).unwrap();
        let foundation = auger::model::buckling::pendulum_stiffness_n_per_m2(&p);
        let ei = p.bending_stiffness_n_m2();
        let dp = 2.0 * (ei * foundation).sqrt();
        let (k, g) = project_beam(&p, |_| foundation);
        let paper_rod = critical_load(&k, &g);
        p.length_m = 150.0;
        p.cells = 128;
        let (k, g) = project_beam(&p, |_| foundation);
        let long = critical_load(&k, &g);
        let (k, g) = pinned_pinned(ei, 150.0, 160, foundation);
        let pinned = critical_load(&k, &g);
        let exact = (1..200)
            .map(|m| {
                let a = m as f64 * std::f64::consts::PI / 150.0;
                ei * a * a + foundation / (a * a)
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "{preset}: DP {:.2} kN; the 48.2 m rod (40 cells) {:.2} kN ({:.4}); 150 m (128 cells) {:.2} kN ({:.4}); pinned–pinned 150 m {:.2} kN against its exact {:.2} kN ({:.5})",
            1e-3 * dp,
            1e-3 * paper_rod,
            paper_rod / dp,
            1e-3 * long,
            long / dp,
            1e-3 * pinned,
            1e-3 * exact,
            pinned / exact
        );
        assert!((long / dp - 1.0).abs() < 0.01);
        assert!((pinned / exact - 1.0).abs() < 0.002);
        assert!((paper_rod / dp - 1.0).abs() < 0.03);
    }
}

/// The §3 rod as the model builds it with a 40 m hole: the 8.2 m from the chuck without wall,
/// the hole's 40 m on the pendulum foundation. With the printed EI it buckles in the span, at
/// the clamped–pinned Euler load `CriticalLoads` states less 3 % (the foundation holds the mouth
/// elastically, not as a pin), far below the Dawson–Paslay load and twice the pinned–pinned
/// span's; with steel's EI the span's Euler load is above F_s and the rod buckles in the hole.
#[test]
fn the_rod_with_a_free_span_buckles_in_the_span() {
    for preset in ["as-printed", "paper"] {
        let mut p = Params::preset(preset).unwrap();
        p.hole_depth_m = Some(40.0);
        let foundation = auger::model::buckling::pendulum_stiffness_n_per_m2(&p);
        let mouth = p.free_span_m();
        let (k, g) = project_beam(&p, |y| if y < mouth { 0.0 } else { foundation });
        let fe = critical_load(&k, &g);
        let loads = CriticalLoads::of(&p);
        let euler = loads.free_span_euler_n.unwrap();
        let ei = p.bending_stiffness_n_m2();
        let pinned = std::f64::consts::PI.powi(2) * ei / (mouth * mouth);
        println!(
            "{preset}: 48.2 m rod, 8.2 m span: FE {:.2} kN ({:.4} of the smaller of F_E and F_s); span pinned–pinned {:.2}, clamped–pinned {:.2}, DP {:.2} kN",
            1e-3 * fe,
            fe / euler.min(loads.sinusoidal_n),
            1e-3 * pinned,
            1e-3 * euler,
            1e-3 * loads.sinusoidal_n
        );
        assert!((fe / euler.min(loads.sinusoidal_n) - 1.0).abs() < 0.05);
    }
}

mod common;

/// The cutting scale of all of the drive's 220 kW cutting at one bit, ε = 1.195·σ_c: the
/// review's 127 kN cutting load at f = 4.65 (the preset's calibrated scale is far smaller).
const FULL_POWER: [&str; 2] = ["--set", "specific_energy_ratio=1.195"];

/// `auger statics` at `FULL_POWER` with `args`, through the binary.
fn statics(args: &[&str]) -> std::process::Output {
    common::auger()
        .args(["statics"])
        .args(FULL_POWER)
        .args(args)
        .output()
        .unwrap()
}

fn statics_json(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["--json"];
    all.extend_from_slice(args);
    let o = statics(&all);
    common::assert_ok(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_statics_command_states_the_buckling_loads_and_warns_past_them() {
    // The paper's steel rod at the default law's 140 kN: straight, no warning.
    let v = statics_json(&[]);
    let b = &v["buckling"];
    let (ei, q, c) = raw(79.6e9);
    let dp = 2.0 * (ei * q / c).sqrt();
    assert!((b["sinusoidal_n"].as_f64().unwrap() / dp - 1.0).abs() < 1e-9);
    assert!((b["helical_n"].as_f64().unwrap() / (2f64.sqrt() * dp) - 1.0).abs() < 1e-9);
    assert_eq!(b["free_span_euler_n"], serde_json::Value::Null);
    assert_eq!(b["state"], "straight");
    assert!((b["load_n"].as_f64().unwrap() / full_power_weight(4.65) - 1.0).abs() < 1e-9);
    assert_eq!(v["warnings"], serde_json::json!([]));
    // The printed G: past F_s = 99.8 kN, below the helical 141.1 kN.
    let v = statics_json(&["--preset", "as-printed"]);
    assert_eq!(v["buckling"]["state"], "sinusoidal");
    let w = v["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 1);
    assert!(w[0].as_str().unwrap().contains("Dawson–Paslay"), "{w:?}");
    let v = statics_json(&["--preset", "as-printed", "--set", "weight_on_bit_n=150000"]);
    assert_eq!(v["buckling"]["state"], "helical");
    assert!(v["warnings"][0].as_str().unwrap().contains("helical"));
    // §3's 40 m hole: the steel rod's 8.2 m span holds 585 kN.
    let v = statics_json(&["--set", "hole_depth_m=40"]);
    let root = clamped_pinned_root();
    let euler = root * root * ei / (8.2 * 8.2);
    let got = v["buckling"]["free_span_euler_n"].as_f64().unwrap();
    assert!((got / euler - 1.0).abs() < 1e-9, "{got} against {euler}");
    assert_eq!(v["buckling"]["free_span_state"], "straight");
    assert_eq!(v["warnings"], serde_json::json!([]));
    // The printed rod's span below its 58.5 kN holds; above, the one-line refusal says why.
    let v = statics_json(&[
        "--preset",
        "as-printed",
        "--set",
        "hole_depth_m=40",
        "--set",
        "weight_on_bit_n=50000",
    ]);
    assert_eq!(v["buckling"]["free_span_state"], "straight");
    let o = statics(&["--preset", "as-printed", "--set", "hole_depth_m=40"]);
    let err = common::failure_text(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("weight_on_bit_n")
            && err.contains("outside the hole")
            && err.contains("58.5 kN"),
        "{err}"
    );
    // The text output says the same.
    let o = statics(&["--preset", "as-printed"]);
    common::assert_ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("buckling in the hole      sinusoidal")
            && text.contains("warning: buckling: the compression in the hole, 140.1 kN"),
        "{text}"
    );
    // A hole deeper than the rod is refused, naming the field and its value.
    let o = statics(&["--set", "hole_depth_m=60"]);
    let err = common::failure_text(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("hole_depth_m = 60"), "{err}");
}

/// `auger simulate` on the CPU for 0.3 s (0.1 s settling) at `FULL_POWER` with `args`: its
/// summary.json.
fn simulate_summary(dir: &std::path::Path, args: &[&str]) -> (serde_json::Value, String) {
    let out = dir.join(args.join("_").replace(['=', '-', '.'], ""));
    let o = common::auger()
        .args(["simulate", "--backend", "cpu", "--duration", "0.3"])
        .args(["--set", "settle_s=0.1"])
        .args(FULL_POWER)
        .args(args)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    common::assert_ok(&o);
    let v = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    (v, String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The default law's weight on bit at `FULL_POWER` and hardness `f`, from the raw numbers:
/// the cutting part W_c = ζ·ε·a·δ (ζ = 0.5, ε = 1.195·10f MPa, a = 0.275 m, δ = 2π·(1/60)/(2π)
/// m per revolution) and the wear flats' W_f = a·ℓ·σ_c (ℓ = 1 mm, σ = σ_c).
fn full_power_weight(f: f64) -> f64 {
    let sigma = 10e6 * f;
    0.5 * 1.195 * sigma * 0.275 * (1.0 / 60.0) + 0.275 * 1e-3 * sigma
}

/// The printed G at f = 4.65 and ε/σ_c = 1.195 puts the weight on bit, 140.1 kN (127.3 kN
/// cutting, 12.8 kN wear flats), past the printed rod's 99.8 kN: summary.json says so, in
/// `buckling` and `warnings`, and so does the console; the paper's steel rod at the same load
/// (below its 316 kN) carries no warning.
#[test]
fn simulate_warns_where_the_weight_on_bit_passes_a_buckling_load() {
    let dir = tempfile::tempdir().unwrap();
    let (v, stderr) = simulate_summary(
        dir.path(),
        &["--preset", "as-printed", "--hardness", "4.65"],
    );
    let load = v["buckling"]["load_n"].as_f64().unwrap();
    assert!(
        (load / full_power_weight(4.65) - 1.0).abs() < 1e-9,
        "{load}"
    );
    assert!((140e3..140.3e3).contains(&load));
    assert_eq!(v["buckling"]["state"], "sinusoidal");
    let warnings = v["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0]
        .as_str()
        .unwrap()
        .contains("(Dawson–Paslay) load 99.8 kN"));
    assert!(stderr.contains("warning: buckling:"), "{stderr}");
    let (v, stderr) = simulate_summary(dir.path(), &["--hardness", "4.65"]);
    assert_eq!(v["buckling"]["state"], "straight");
    assert!(v["buckling"]["load_n"].as_f64().unwrap() > 126e3);
    assert!((v["buckling"]["sinusoidal_n"].as_f64().unwrap() - 315.5e3).abs() < 0.1e3);
    assert_eq!(v["warnings"], serde_json::json!([]));
    assert!(!stderr.contains("buckling"), "{stderr}");
}

/// A sweep of the printed rod over f = 4.65 and 2.7 with the clearance drawn (F_s from
/// 97.8 to 101.8 kN, F_hel from 138.4 to 144.0 kN): every rod of the first grid point
/// (140.1 kN) passes its sinusoidal load, those whose clearance is wide enough its helical one,
/// and none of the second (81.4 kN). The counts are checked against each rod's drawn clearance
/// in instances.csv and the closed forms; results.json names the first grid point in its
/// warnings and report.html lists the same warning.
#[test]
fn a_sweep_names_the_grid_points_past_a_buckling_load() {
    let dir = tempfile::tempdir().unwrap();
    let text = "[sweep]\npreset = \"as-printed\"\ninstances = 3\nseed = 2\n\
                [overrides]\nduration_s = 0.3\nsettle_s = 0.1\nspecific_energy_ratio = 1.195\n\
                [grid]\nhardness_f = [4.65, 2.7]\n\
                [random.clearance_m]\ndist = \"uniform\"\nlow = 0.048\nhigh = 0.052\n";
    let (o, out) = common::sweep_text(dir.path(), "printed", text, &["--csv"]);
    common::assert_ok(&o);
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    let groups = v["buckling"]["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    // Each rod's loads from its drawn clearance, counted per grid point.
    let csv = std::fs::read_to_string(out.join("instances.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (group, clearance) = (column("group"), column("clearance_m"));
    let (ei, q, _) = raw(7.96e9);
    let mut expected = [[0u64; 3]; 2];
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let g: usize = cells[group].parse().unwrap();
        let c: f64 = cells[clearance].parse().unwrap();
        let w = full_power_weight([4.65, 2.7][g]);
        let dp = 2.0 * (ei * q / c).sqrt();
        expected[g][0] += 1;
        expected[g][1] += u64::from(w >= dp);
        expected[g][2] += u64::from(w >= 2f64.sqrt() * dp);
    }
    println!("rods, past F_s, past F_hel per grid point: {expected:?}");
    for (g, e) in expected.iter().enumerate() {
        assert_eq!(groups[g]["rods"], e[0]);
        assert_eq!(groups[g]["rods_past_sinusoidal"], e[1]);
        assert_eq!(groups[g]["rods_past_helical"], e[2]);
    }
    assert_eq!(expected[0][..2], [3, 3]);
    assert_eq!(expected[1][1], 0);
    assert_eq!(groups[0]["at_grid_point"]["state"], "sinusoidal");
    assert_eq!(groups[1]["at_grid_point"]["state"], "straight");
    assert_eq!(
        groups[0]["rods_past_free_span_euler"],
        serde_json::Value::Null
    );
    let warnings = v["warnings"].as_array().unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = warnings[0].as_str().unwrap();
    assert!(
        w.contains("grid point 0 (hardness_f = 4.65)") && w.contains("3 of 3 rods"),
        "{w}"
    );
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let section = html
        .split("<h2>Warnings</h2>")
        .nth(1)
        .expect("a warnings section");
    assert!(
        section.contains("grid point 0 (hardness_f = 4.65)"),
        "{section}"
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("warning: buckling: grid point 0"));
    // The steel rod in §3's 40 m hole at the preset's own cutting scale: its span holds 585 kN.
    let text = "[sweep]\ninstances = 2\nseed = 2\n\
                [overrides]\nduration_s = 0.3\nsettle_s = 0.1\nhole_depth_m = 40.0\n";
    let (o, out) = common::sweep_text(dir.path(), "steel", text, &[]);
    common::assert_ok(&o);
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["buckling"]["groups"][0]["rods_past_free_span_euler"], 0);
    assert_eq!(v["warnings"], serde_json::json!([]));
}

/// The sweep's check sets only the instance parameters that enter the weight on bit or the
/// critical loads (`AFFECTING`), each as `Params::set` would: every other one leaves them as
/// they are.
#[test]
fn only_the_affecting_instance_parameters_move_the_check() {
    use auger::sweep::plan::INSTANCE_PARAMETERS;
    use auger::sweep::results::buckling::AFFECTING;
    let mut base = Params::paper();
    base.hole_depth_m = Some(40.0);
    let at = Buckling::at_weight_on_bit(&base);
    for &name in INSTANCE_PARAMETERS {
        let mut p = base.clone();
        let v = 1.1 * p.to_json()[name].as_f64().unwrap_or(4.0) + 0.001;
        p.set(name, &format!("{v}")).unwrap();
        let moved = Buckling::at_weight_on_bit(&p) != at;
        let setter = AFFECTING.iter().find(|(n, _)| *n == name);
        assert_eq!(moved, setter.is_some(), "{name}");
        if let Some((_, set)) = setter {
            let mut q = base.clone();
            set(&mut q, v);
            assert_eq!(q, p, "{name}: the setter sets it");
        }
    }
}
