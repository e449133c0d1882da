//! The axial load's geometric stiffness in the time step, against the beam-column statics solved
//! independently in f64: a short rod clear of the wall, loaded by the cutting law's weight on
//! bit (two thirds of its clamped–pinned Euler load), settles where (K − K_g(W₀))·w = F_gravity puts it,
//! which is measurably further than the plain beam's sag; with the switch off it stays at the
//! plain beam's equilibrium (the vibration's mean offset ~0).

use auger::backend::Engine;
use auger::low_level::setup::Tables;
use auger::model::instance::InstanceParams;
use auger::model::rod::RodMatrices;
use auger::model::statics::gravity_loads;
use auger::observe::Observables;
use auger::Params;

/// A 6 m rod in a hole far wider than its sag, without pick-load noise, the load ramped in
/// over 0.5 s and observed over two whole revolutions after 2 s of settling: the printed rod
/// under the `rate` law at the drive power's cutting scale, whose 81 kN is three quarters of
/// its Euler load (steel's rod would need 0.8 MN).
fn short_rod(geometric: bool) -> Params {
    let mut p = Params::preset("as-printed").unwrap();
    p.bit_law = auger::model::params::BitLaw::Rate;
    p.specific_energy_ratio = 1.195;
    p.length_m = 6.0;
    p.cells = 10;
    p.clearance_m = 0.5;
    p.hardness_f = 2.7;
    p.perturbation_std = 0.0;
    p.spin_up_s = 0.5;
    p.settle_s = 2.0;
    p.duration_s = 4.0;
    p.measure_points_m = vec![3.3];
    p.geometric_stiffness = geometric;
    p.validate().unwrap();
    p
}

fn run(p: &Params) -> Observables {
    let tables = Tables::<f32>::new(p);
    let ip = InstanceParams::new(p, 5, 0);
    Engine::cpu(1)
        .run(&tables, &[ip], &auger::progress::Stage::quiet())
        .unwrap()
        .remove(0)
}

/// The static z deflection of every lateral DOF under gravity with the elements compressed by
/// `compression_n` (no wall contact), in f64.
fn beam_column_sag(p: &Params, compression_n: f64) -> Vec<f64> {
    let rod = RodMatrices::new(p);
    let (gravity, _) = gravity_loads(p, &rod);
    let kg = rod.lateral_geometric_stiffness(&vec![compression_n; rod.nodes]);
    rod.lateral
        .stiffness
        .combine(1.0, &kg, -1.0)
        .factor()
        .expect("below the buckling load")
        .solve_one(&gravity)
}

#[test]
fn a_compressed_rod_settles_at_the_beam_columns_equilibrium() {
    let p = short_rod(true);
    let ip = InstanceParams::new(&p, 5, 0);
    let w0 = ip.bit_weight_n as f64;
    let ei = p.bending_stiffness_n_m2();
    let euler_clamped_pinned = 20.19 * ei / (p.length_m * p.length_m);
    assert!(
        (0.3..0.8).contains(&(w0 / euler_clamped_pinned)),
        "the load {w0} N should be well below, but a fair part of, the Euler load {euler_clamped_pinned} N"
    );
    let plain = beam_column_sag(&p, 0.0);
    let loaded = beam_column_sag(&p, w0);
    let bit = 2 * p.cells as usize;
    // The measure point at 3.3 m: between nodes 5 (3.3 m) exactly.
    let node = 5;
    let expected_drop = plain[2 * node] - loaded[2 * node];
    let expected_tilt = loaded[bit + 1] - plain[bit + 1];
    assert!(
        expected_drop > 1e-4,
        "the compression should deepen the sag measurably: {expected_drop} m"
    );
    let o = run(&p);
    let mean_radius_m = 1e-3 * o.points[0].mean_radius_mm;
    let tilt = 1e-3 * o.mean_bit_tilt_z_mrad;
    eprintln!(
        "extra sag {mean_radius_m:.6e} m (statics {expected_drop:.6e}), extra tilt {tilt:.6e} rad (statics {expected_tilt:.6e})"
    );
    let within = |got: f64, want: f64, tol: f64, what: &str| {
        assert!(
            ((got - want) / want).abs() < tol,
            "{what}: the step settles at {got}, the beam-column statics give {want} (±{} %)",
            100.0 * tol
        );
    };
    within(mean_radius_m, expected_drop, 0.02, "extra sag at 3.3 m (m)");
    within(tilt, expected_tilt, 0.02, "extra bit tilt (rad)");
}

#[test]
fn without_the_switch_the_rod_stays_at_the_plain_beams_equilibrium() {
    let on = run(&short_rod(true));
    let off = run(&short_rod(false));
    // Off, only the rotating pick loads and the vibration move the rod: its mean offset is
    // under a tenth of the compression's extra sag.
    assert!(
        off.points[0].mean_radius_mm < 0.1 * on.points[0].mean_radius_mm,
        "off: {} mm, on: {} mm",
        off.points[0].mean_radius_mm,
        on.points[0].mean_radius_mm
    );
}
