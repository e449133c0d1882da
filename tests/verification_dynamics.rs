//! The engine's dynamics against independent references: beam theory, energy, convergence in
//! Δt, the f64 run of the same step, and the paper's trends.

mod common;

use auger::low_level::cpu::Batch;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::setup::Tables;
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::model::rod::RodMatrices;
use auger::model::statics;
use auger::Params;
use common::{rel, run_one, short_paper};

#[test]
fn static_sag_without_wall_matches_clamped_pinned_beam_theory() {
    let mut p = Params::paper();
    p.clearance_m = 1e3; // no wall
    let rod = RodMatrices::new(&p);
    let straight = HoleShape::straight(rod.nodes);
    let z = statics::lateral_equilibrium(&p, &rod, &InstanceParams::new(&p, 1, 0), &straight).z;
    let (q, l, ei) = (
        p.mass_per_m() * p.gravity_m_s2,
        p.length_m,
        p.bending_stiffness_n_m2(),
    );
    // Clamped at y = 0, pinned at y = L, uniform load q: w = q·y²(3L² − 5Ly + 2y²)/(48EI).
    let beam = |y: f64| -q * y * y * (3.0 * l * l - 5.0 * l * y + 2.0 * y * y) / (48.0 * ei);
    let max_sag = (0..rod.nodes)
        .map(|i| beam(rod.node_y[i]).abs())
        .fold(0.0, f64::max);
    let worst = (0..p.cells as usize)
        .map(|i| (z[2 * i] - beam(rod.node_y[i])).abs() / max_sag)
        .fold(0.0, f64::max);
    println!(
        "static sag: max {max_sag:.3} m, worst nodal error {:.4} % of it",
        100.0 * worst
    );
    assert!(worst < 0.01);
}

#[test]
fn the_rod_rests_on_the_wall_with_small_penetration() {
    let p = Params::paper();
    let rod = RodMatrices::new(&p);
    let inst = InstanceParams::new(&p, 1, 0);
    let z = statics::lateral_equilibrium(&p, &rod, &inst, &HoleShape::straight(rod.nodes)).z;
    // Far from the chuck the rod lies on the bottom of the hole.
    for i in 10..30 {
        let e = -z[2 * i] - p.clearance_m;
        assert!(e > 0.0 && e < 1e-4, "node {i}: penetration {e}");
    }
}

#[test]
fn penetration_stays_under_the_wall_yield_limit() {
    // Bound: the wall's elastic range ΔM (2 mm): with the default wall stiffness the rod never
    // pushes the wall past yield.
    for f in [4.65, 2.7] {
        let mut p = short_paper(3.0);
        p.hardness_f = f;
        let o = run_one::<f32>(&p, 7);
        println!("f = {f}: max penetration {:.4} mm", o.max_penetration_mm);
        assert!(o.max_penetration_mm < 1e3 * p.wall_yield_m);
        assert!(o.max_penetration_mm > 0.0, "the rod touches the wall");
    }
}

/// Energy ½vᵀMv + ½uᵀKu of the lateral x plane of lane 0, with v from the scheme's history.
fn lateral_energy(b: &Batch<f64>, p: &Params, rod: &RodMatrices) -> f64 {
    let n = 2 * rod.nodes;
    let h = &b.lateral_x.h;
    let u: Vec<f64> = (0..n).map(|i| h[0][i]).collect();
    let v: Vec<f64> = match p.integrator {
        Integrator::Newmark => (0..n).map(|i| h[1][i]).collect(),
        Integrator::Houbolt => (0..n)
            .map(|i| (1.5 * h[1][i] - 0.5 * h[2][i]) / p.dt_s)
            .collect(),
    };
    let ku = rod.lateral.stiffness.mul_vec(&u);
    0.5 * (0..n)
        .map(|i| rod.lateral.mass[i] * v[i] * v[i] + u[i] * ku[i])
        .sum::<f64>()
}

fn free_rod(integrator: Integrator) -> Params {
    let mut p = Params::paper();
    p.integrator = integrator;
    p.damping_s = 0.0;
    p.clearance_m = 1e3;
    p.gravity_m_s2 = 0.0;
    p.cutting_force_ratio = 0.0;
    p.specific_energy_ratio = 0.0;
    p.wear_flat_length_m = 0.0;
    p.perturbation_std = 0.0;
    p
}

fn energy_history(p: &Params, steps: usize) -> Vec<f64> {
    let tables = Tables::<f64>::new(p);
    let rod = RodMatrices::new(p);
    let mut b = Batch::new(&tables, vec![InstanceParams::new(p, 1, 0)]);
    // Released from the static shape under a 1 kN point load at mid-rod.
    let mut f = vec![0.0; 2 * rod.nodes];
    f[2 * 20] = 1e3;
    let shape = rod.lateral.stiffness.factor().unwrap().solve_one(&f);
    b.lateral_x.h[0].copy_from_slice(&shape);
    let mut e = vec![lateral_energy(&b, p, &rod)];
    for _ in 0..steps {
        b.step();
        e.push(lateral_energy(&b, p, &rod));
    }
    e
}

#[test]
fn undamped_free_rod_conserves_energy_with_newmark() {
    let e = energy_history(&free_rod(Integrator::Newmark), 5000);
    let drift = e.iter().map(|x| rel(*x, e[0])).fold(0.0, f64::max);
    println!(
        "Newmark: initial energy {:.4e} J, max relative drift {drift:.2e}",
        e[0]
    );
    assert!(drift < 1e-6);
}

#[test]
fn undamped_free_rod_energy_stays_bounded_with_houbolt() {
    let e = energy_history(&free_rod(Integrator::Houbolt), 5000);
    let max = e.iter().cloned().fold(0.0, f64::max);
    let last = *e.last().unwrap();
    println!(
        "Houbolt: max energy / initial {:.6}, final / initial {:.6}",
        max / e[0],
        last / e[0]
    );
    assert!(max <= e[0] * 1.001, "Houbolt must not add energy");
    assert!(
        last > 0.5 * e[0],
        "the low modes keep their energy over 1 s"
    );
}

fn observables_vector(o: &auger::observe::Observables) -> Vec<(String, f64)> {
    let mut v = vec![];
    for (i, pt) in o.points.iter().enumerate() {
        v.push((format!("p{} max radius", i + 1), pt.max_radius_mm));
        v.push((format!("p{} mean radius", i + 1), pt.mean_radius_mm));
        v.push((
            format!("p{} peak axial velocity", i + 1),
            pt.peak_axial_velocity_mm_s,
        ));
    }
    v
}

#[test]
fn halving_the_time_step_changes_observables_by_under_two_percent() {
    let coarse = short_paper(3.0);
    let mut fine = coarse.clone();
    fine.dt_s = coarse.dt_s / 2.0;
    let (a, b) = (run_one::<f32>(&coarse, 3), run_one::<f32>(&fine, 3));
    for ((name, x), (_, y)) in observables_vector(&a).iter().zip(observables_vector(&b)) {
        println!(
            "{name}: Δt {x:.4}, Δt/2 {y:.4}, change {:.3} %",
            100.0 * rel(*x, y)
        );
        assert!(
            rel(*x, y) < 0.02,
            "{name} changed by {:.2} %",
            100.0 * rel(*x, y)
        );
    }
}

#[test]
fn f32_step_stays_close_to_the_f64_step() {
    let p = short_paper(3.0);
    let (a, b) = (run_one::<f32>(&p, 5), run_one::<f64>(&p, 5));
    let mut worst = 0.0f64;
    for ((name, x), (_, y)) in observables_vector(&a).iter().zip(observables_vector(&b)) {
        println!(
            "{name}: f32 {x:.5}, f64 {y:.5}, drift {:.4} %",
            100.0 * rel(*x, y)
        );
        worst = worst.max(rel(*x, y));
    }
    println!("worst f32 drift from f64: {:.4} %", 100.0 * worst);
    assert!(worst < 0.01);
}

#[test]
fn deterministic_case_shows_the_papers_trends() {
    let mut peaks = vec![];
    for f in [4.65, 3.7, 2.7] {
        let mut p = short_paper(4.0);
        p.hardness_f = f;
        let o = run_one::<f32>(&p, 1);
        let r: Vec<f64> = o.points.iter().map(|x| x.max_radius_mm).collect();
        let fit = auger::simulate::fit_of(&p, &o).unwrap();
        println!(
            "f = {f}: max radius {r:.3?} mm, fit b = {:.4}/m",
            fit.b_per_m
        );
        assert!(
            r.windows(2).all(|w| w[1] > w[0]),
            "radius grows with depth at f = {f}"
        );
        assert!(fit.b_per_m > 0.0);
        let peak = o
            .points
            .iter()
            .map(|x| x.peak_axial_velocity_mm_s)
            .fold(0.0, f64::max);
        peaks.push(peak);
    }
    println!("peak axial velocity (mm/s) at f = 4.65, 3.7, 2.7: {peaks:.3?}");
    assert!(
        peaks[0] > peaks[1] && peaks[1] > peaks[2],
        "peak axial velocity rises with f"
    );
}

/// ω_bit/Ω of lane 0 at every step of `p`'s run.
/// With `at_rest`, the torsion and axial histories start with zero acceleration (as before the
/// consistent start), to show what the consistent start removes.
fn bit_speed_series(p: &Params, at_rest: bool) -> Vec<f64> {
    use auger::low_level::integrate::system::History;
    let tables = Tables::<f32>::new(p);
    let mut batch = Batch::new(&tables, vec![InstanceParams::new(p, 2, 0)]);
    if at_rest {
        let n = batch.torsion.h[0].len();
        batch.torsion = History::at_rest(vec![0.0; n], p.integrator);
        batch.axial = History::at_rest(vec![0.0; n], p.integrator);
    }
    let mut out = vec![];
    batch.run_with(p.steps(), |b| out.push(b.bit_speed_ratio_now(0)));
    out
}

#[test]
fn a_spin_up_starts_without_a_velocity_kick() {
    // A spin-up's s̈ jumps at t = 0; a history at rest with zero acceleration meets it with a
    // forcing step, which Houbolt turns into a lasting velocity error of about a0·Δt/2 (so it
    // halves with Δt). Started consistently, Δt and Δt/2 agree to second order in Δt.
    let mut coarse = short_paper(0.6);
    // The `rate` law: a face without the wear flats' contact threshold, which a bit starting at
    // rest on the face crosses in its first step, so that only the history's start differs.
    coarse.bit_law = auger::model::params::BitLaw::Rate;
    coarse.spin_up_s = 0.5;
    coarse.settle_s = 0.1;
    coarse.perturbation_std = 0.0;
    // Friction resolved at this step (limits::friction_step), so that only the start differs.
    coarse.friction_regularisation_m_s = 0.1;
    let mut fine = coarse.clone();
    fine.dt_s = coarse.dt_s / 2.0;
    // Compare on the coarse grid through the first 0.2 s (the kick would ring from t = 0).
    let steps = (0.2 / coarse.dt_s) as usize;
    let worst_of = |at_rest: bool| {
        let (a, b) = (
            bit_speed_series(&coarse, at_rest),
            bit_speed_series(&fine, at_rest),
        );
        (0..steps)
            .map(|k| (a[k] - b[2 * k + 1]).abs())
            .fold(0.0f64, f64::max)
    };
    let worst = worst_of(false);
    println!(
        "largest |Δ(ω_bit/Ω)| between Δt and Δt/2 over 0.2 s of spin-up: {worst:.3e} (with the history at rest: {:.3e})",
        worst_of(true)
    );
    // Measured: 2.4e-4 started consistently, 1.8e-3 with the at-rest history.
    assert!(worst < 6e-4, "Δt and Δt/2 differ by {worst:.3e} in ω_bit/Ω");
}

#[test]
fn a_node_resting_on_the_wall_makes_no_impacts() {
    // Without stabilizers points 2–5 lie on the wall throughout (contact fraction 1): a node
    // that never leaves the wall has hit it zero times.
    let o = run_one::<f32>(&short_paper(2.0), 1);
    for (k, pt) in o.points.iter().enumerate().skip(1) {
        if pt.contact_fraction == 1.0 {
            assert_eq!(pt.impacts, 0.0, "point {}", k + 1);
        }
    }
    assert!(o.points[1..].iter().any(|pt| pt.contact_fraction == 1.0));
}

/// `axial_frequency_hz` is documented as the mean-crossing rate / 2 of the axial vibration
/// velocity, counted as zero crossings because that signal's mean is zero. Checked on the
/// paper's cases against the every-step series: the premise (mean ≪ RMS), and the count of
/// crossings of the series' own mean against the observable.
#[test]
fn axial_frequency_is_the_mean_crossing_rate_of_the_vibration_velocity() {
    for f in [4.65, 2.7] {
        let mut p = short_paper(5.0);
        p.hardness_f = f;
        let sim = auger::simulate::simulate(&p, 1, 1, &auger::backend::Engine::cpu(1)).unwrap();
        for (k, obs) in sim.observables.points.iter().enumerate() {
            let v: Vec<f64> = sim
                .samples
                .iter()
                .filter(|s| s.time_s >= p.settle_s - 1e-9)
                .map(|s| s.points[k][3])
                .collect();
            let n = v.len() as f64;
            let mean = v.iter().sum::<f64>() / n;
            let rms = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n).sqrt();
            assert!(
                mean.abs() < 0.05 * rms,
                "f = {f}, point {k}: mean {mean:e}, rms {rms:e}"
            );
            let crossings = v
                .windows(2)
                .filter(|w| (w[0] - mean) * (w[1] - mean) < 0.0)
                .count() as f64;
            let observed_s = p.duration_s - p.settle_s;
            let reference = crossings / (2.0 * observed_s);
            // The small mean moves a crossing or two; two crossings are 1/(observed time) Hz.
            assert!(
                (obs.axial_frequency_hz - reference).abs() <= 1.0 / observed_s + 1e-9,
                "f = {f}, point {k}: {} Hz against the mean-crossing rate {reference} Hz",
                obs.axial_frequency_hz
            );
        }
    }
}
