//! The implicit schemes on a single undamped oscillator against their amplification matrices:
//! Houbolt's numerical period elongation and amplitude decay come from the roots of
//! (2 + Ω²)λ³ − 5λ² + 4λ − 1 = 0 (Ω = ωΔt); Newmark's average acceleration has no decay and
//! ω̄Δt = 2·atan(Ω/2).

use auger::low_level::integrate::banded::BandedMatrix;
use auger::low_level::integrate::effective::SystemTables;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::integrate::system::{
    integrate_system, ForceRows, History, Scheme, StepOutputs,
};
use auger::model::rod::LinearSystem;

/// Simulates x'' + ω²x = 0 from x = cos(ωt) and returns the samples x[0..steps].
fn oscillate(integrator: Integrator, omega: f64, dt: f64, steps: usize) -> Vec<f64> {
    let mut k = BandedMatrix::zeros(1, 1);
    k.add(0, 0, omega * omega);
    let sys = LinearSystem {
        mass: vec![1.0],
        stiffness: k,
    };
    let tables = SystemTables::<f64>::new(&sys.mass, &sys.stiffness, integrator, dt, 0.0);
    let exact = |t: f64| (omega * t).cos();
    let mut hist = History {
        h: match integrator {
            Integrator::Houbolt => [
                vec![1.0],
                vec![exact(0.0) - exact(-dt)],
                vec![exact(-dt) - exact(-2.0 * dt)],
            ],
            Integrator::Newmark => [vec![1.0], vec![0.0], vec![-omega * omega]],
        },
    };
    let scheme = Scheme {
        integrator,
        dt,
        damping: 0.0,
    };
    let (mut pivoted, mut vel) = (vec![], vec![0.0]);
    let mut out = vec![1.0];
    for _ in 1..steps {
        integrate_system(
            &mut hist,
            &tables,
            ForceRows {
                rows: &[0.0],
                every: 1,
            },
            &mut pivoted,
            StepOutputs {
                velocity: Some(&mut vel),
                increments: None,
            },
            None,
            None,
            scheme,
            1,
        );
        out.push(hist.h[0][0]);
    }
    out
}

/// Mean period (in steps) from upward zero crossings and the mean per-period amplitude ratio
/// from successive maxima, skipping the first cycle.
fn period_and_decay(x: &[f64]) -> (f64, f64) {
    let mut ups = vec![];
    for i in 1..x.len() {
        if x[i - 1] < 0.0 && x[i] >= 0.0 {
            ups.push(i as f64 - 1.0 + x[i - 1] / (x[i - 1] - x[i]));
        }
    }
    let period = (ups[ups.len() - 1] - ups[1]) / (ups.len() - 2) as f64;
    let mut peaks = vec![];
    for w in ups.windows(2).skip(1) {
        let (a, b) = (w[0].ceil() as usize, w[1].floor() as usize);
        peaks.push(x[a..=b].iter().cloned().fold(f64::MIN, f64::max));
    }
    let decay = (peaks[peaks.len() - 1] / peaks[0]).powf(1.0 / (peaks.len() - 1) as f64);
    (period, decay)
}

/// Roots of a cubic by Durand–Kerner.
fn cubic_roots(c: [f64; 4]) -> [(f64, f64); 3] {
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let p = |z: C| {
        let mut acc = (c[0], 0.0);
        for &ci in &c[1..] {
            acc = mul(acc, z);
            acc.0 += ci;
        }
        div(acc, (c[0], 0.0))
    };
    let mut r: [C; 3] = [(0.4, 0.9), (0.4, 0.9), (0.4, 0.9)];
    r[1] = mul(r[0], r[0]);
    r[2] = mul(r[1], r[0]);
    for _ in 0..500 {
        for i in 0..3 {
            let mut den = (1.0, 0.0);
            for j in 0..3 {
                if i != j {
                    den = mul(den, (r[i].0 - r[j].0, r[i].1 - r[j].1));
                }
            }
            let step = div(p(r[i]), den);
            r[i] = (r[i].0 - step.0, r[i].1 - step.1);
        }
    }
    r
}

#[test]
fn houbolt_period_elongation_and_decay_match_its_characteristic_roots() {
    let omega = std::f64::consts::TAU; // T = 1 s
    for &dt_over_t in &[0.02, 0.05, 0.1] {
        let dt = dt_over_t;
        let big = omega * dt;
        let roots = cubic_roots([2.0 + big * big, -5.0, 4.0, -1.0]);
        let principal = roots
            .iter()
            .cloned()
            .fold((0.0, 0.0), |best, z| if z.1 > best.1 { z } else { best });
        let (rho, phi) = (
            (principal.0.powi(2) + principal.1.powi(2)).sqrt(),
            principal.1.atan2(principal.0),
        );
        let steps_per_period = std::f64::consts::TAU / phi;
        let ref_elongation = steps_per_period * dt - 1.0;
        let ref_decay = rho.powf(steps_per_period);
        let x = oscillate(Integrator::Houbolt, omega, dt, (12.0 / dt) as usize);
        let (period, decay) = period_and_decay(&x);
        let elongation = period * dt - 1.0;
        println!(
            "Houbolt Δt/T = {dt_over_t}: period elongation {:.3} % (roots {:.3} %), amplitude ratio per period {:.4} (roots {:.4})",
            100.0 * elongation, 100.0 * ref_elongation, decay, ref_decay
        );
        assert!((elongation - ref_elongation).abs() < 0.002 + 0.02 * ref_elongation);
        assert!((decay - ref_decay).abs() < 0.005);
        assert!(decay < 1.0, "Houbolt must damp");
    }
}

#[test]
fn newmark_conserves_amplitude_and_matches_its_period() {
    let omega = std::f64::consts::TAU;
    let dt = 0.05;
    let x = oscillate(Integrator::Newmark, omega, dt, (12.0 / dt) as usize);
    let (period, decay) = period_and_decay(&x);
    let reference = std::f64::consts::TAU / (2.0 * (omega * dt / 2.0).atan());
    println!("Newmark Δt/T = 0.05: period {period:.4} steps (theory {reference:.4}), amplitude ratio {decay:.6}");
    assert!((period - reference).abs() / reference < 1e-3);
    assert!((decay - 1.0).abs() < 2e-3);
}
