//! Natural frequencies of the discretised chains against the continuous shaft (MODEL.md):
//! clamped at y = −Δl/2 with the bit's inertia at its tip, β·tan β = (distributed)/(tip),
//! f = β·c/(2π·L_e), L_e = L + Δl/2.

use auger::model::rod::RodMatrices;
use auger::Params;

/// The first `count` roots of β·tan β = ratio.
fn tip_mass_roots(ratio: f64, count: usize) -> Vec<f64> {
    use std::f64::consts::PI;
    (0..count)
        .map(|k| {
            // Root k lies in (kπ, kπ + π/2): bisection on g(β) = β·sin β − ratio·cos β.
            let (mut lo, mut hi) = (k as f64 * PI + 1e-12, k as f64 * PI + PI / 2.0 - 1e-12);
            let g = |b: f64| b * b.sin() - ratio * b.cos();
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if g(lo) * g(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            0.5 * (lo + hi)
        })
        .collect()
}

fn stiff_drive() -> Params {
    let mut p = Params::paper();
    // The continuous solution has a rigid clamp: make the drive's own springs rigid.
    p.drive_torsional_stiffness_n_m_per_rad = 1e15;
    p.drive_axial_stiffness_n_per_m = 1e18;
    p
}

/// Compares a chain's first three frequencies with the continuous solution for the ratio of
/// distributed to tip inertia and the wave speed c.
fn check_chain(name: &str, p: &Params, ratio: f64, c: f64, numeric: &[f64]) {
    let le = p.length_m + 0.5 * p.cell_length_m();
    let analytic = tip_mass_roots(ratio, 3)
        .into_iter()
        .map(|b| b * c / (std::f64::consts::TAU * le));
    for (k, (a, n)) in analytic.zip(numeric).enumerate() {
        let err = (n - a).abs() / a;
        println!(
            "{name} mode {}: analytic {a:.4} Hz, chain {n:.4} Hz, error {:.3} %",
            k + 1,
            100.0 * err
        );
        assert!(
            err < [0.002, 0.01, 0.02][k],
            "{name} mode {} off by {:.3} %",
            k + 1,
            100.0 * err
        );
    }
}

#[test]
fn torsional_frequencies_match_the_continuous_shaft() {
    let p = stiff_drive();
    let le = p.length_m + 0.5 * p.cell_length_m();
    let ratio = p.density_kg_m3 * p.polar_moment_m4 * le / p.bit_inertia_kg_m2;
    let c = (p.shear_modulus_pa / p.density_kg_m3).sqrt();
    check_chain(
        "torsional",
        &p,
        ratio,
        c,
        &RodMatrices::new(&p).torsion.natural_frequencies_hz(),
    );
}

#[test]
fn axial_frequencies_match_the_continuous_bar() {
    let p = stiff_drive();
    let le = p.length_m + 0.5 * p.cell_length_m();
    let ratio = p.mass_per_m() * le / p.bit_mass_kg;
    let c = (p.young_modulus_pa * p.area_m2 / p.mass_per_m()).sqrt();
    check_chain(
        "axial",
        &p,
        ratio,
        c,
        &RodMatrices::new(&p).axial.natural_frequencies_hz(),
    );
}

#[test]
fn lateral_frequencies_match_a_clamped_pinned_beam() {
    // The face spring (1e8 N/m against the beam's 3EI/L³ ≈ 5 N/m) pins the bit end; the first
    // clamped–pinned root is βL = 3.9266, and the bit's mass sits on the support.
    let p = Params::paper();
    let omega = 3.926_602_f64.powi(2) * (p.bending_stiffness_n_m2() / p.mass_per_m()).sqrt()
        / (p.length_m * p.length_m);
    let analytic = omega / std::f64::consts::TAU;
    let numeric = RodMatrices::new(&p).lateral.natural_frequencies_hz()[0];
    let err = (numeric - analytic).abs() / analytic;
    println!(
        "lateral mode 1: analytic {analytic:.5} Hz, beam {numeric:.5} Hz, error {:.3} %",
        100.0 * err
    );
    assert!(err < 0.01);
}

#[test]
fn modes_cli_prints_the_same_frequencies_as_json() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_auger"))
        .args(["modes", "--json", "--count", "3"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rod = RodMatrices::new(&Params::paper());
    let t = rod.torsion.natural_frequencies_hz();
    for (k, f) in v["torsional_hz"].as_array().unwrap().iter().enumerate() {
        assert!((f.as_f64().unwrap() - t[k]).abs() < 1e-9);
    }
    for key in ["axial_hz", "lateral_hz"] {
        let list: Vec<f64> = v[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(list.len(), 3);
        assert!(list.windows(2).all(|w| w[0] <= w[1]), "{key} ascending");
    }
    for key in [
        "length_m",
        "cells",
        "shear_modulus_pa",
        "polar_moment_m4",
        "density_kg_m3",
        "bit_inertia_kg_m2",
        "drive_torsional_stiffness_n_m_per_rad",
        "young_modulus_pa",
        "area_m2",
        "bit_mass_kg",
        "hardness_f",
    ] {
        assert!(
            v["parameters"].get(key).is_some(),
            "parameters.{key} missing"
        );
    }
}
