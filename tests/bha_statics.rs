//! The BHA statics against the classic results, on the paper's rod as printed (the `as-printed`
//! preset: EI = 1.95·10⁵ N·m² from the printed G, q = 638 N/m, 50 mm flight clearance) in a straight level hole with the bit
//! held at the hole's centre: the slick pendulum's closed forms without and with the axial
//! compression (beam-column), the classic trio of stabilizer placements, and the weight on bit's
//! effect on a pendulum and a fulcrum.

use auger::model::bha::{solve, BhaResult, BhaSetup};
use auger::Params;

fn paper() -> Params {
    Params::preset("as-printed").unwrap()
}

fn run(setup: impl FnOnce(&mut BhaSetup)) -> BhaResult {
    run_on(&paper(), setup)
}

fn run_on(p: &Params, setup: impl FnOnce(&mut BhaSetup)) -> BhaResult {
    let mut s = BhaSetup::of(p);
    setup(&mut s);
    solve(p, &s).unwrap()
}

/// The paper's rod against a wall 1000 times stiffer: the rigid wall the closed forms assume.
fn rigid_wall() -> Params {
    let mut p = paper();
    p.wall_stiffness_per_hardness_n_per_m *= 1000.0;
    p
}

/// The elastic coal wall's foundation length (4·EI/k)^¼: over about this the rod meets it.
fn foundation_length(p: &Params) -> f64 {
    (4.0 * p.bending_stiffness_n_m2() * p.cell_length_m() / p.wall_stiffness_n_per_m()).powf(0.25)
}

fn within(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        ((got - want) / want).abs() < tol,
        "{what}: {got} against {want} (±{} %)",
        100.0 * tol
    );
}

/// The slick pendulum's closed forms without axial load: L_t = (24·EI·c/q)^¼, the bit's side
/// force −q·L_t/2 and its tilt 2c/L_t (upward).
#[test]
fn a_slick_rod_without_axial_load_matches_the_closed_form() {
    let p = paper();
    let (ei, q, c) = (
        p.bending_stiffness_n_m2(),
        9.81 * p.mass_per_m(),
        p.clearance_m,
    );
    within(ei, 1.95e5, 0.01, "EI");
    within(q, 638.0, 0.01, "q");
    let lt = (24.0 * ei * c / q).powf(0.25);
    within(lt, 4.376, 0.001, "the closed form's L_t");
    let r = run(|s| s.weight_on_bit_n = 0.0);
    within(r.tangency_from_bit_m.unwrap(), lt, 0.03, "tangency");
    let touch = r.first_contact_from_bit_m.unwrap();
    assert!(
        touch < lt && lt - touch < 1.5 * foundation_length(&p),
        "first contact {touch} m"
    );
    let rigid = run_on(&rigid_wall(), |s| s.weight_on_bit_n = 0.0);
    within(
        rigid.tangency_from_bit_m.unwrap(),
        lt,
        0.005,
        "tangency on a rigid wall",
    );
    within(r.bit_side_force_n.z, -q * lt / 2.0, 0.03, "side force");
    within(r.bit_tilt_rad.z, 2.0 * c / lt, 0.03, "tilt");
    within(
        r.bit_side_force_n.z,
        -1396.0,
        0.03,
        "side force (the issue's number)",
    );
    within(r.bit_tilt_rad.z, 0.02285, 0.03, "tilt (the issue's number)");
}

/// The beam-column closed form at 49.5 kN compression: the tangency where the compressed
/// span's equilibrium meets the wall (L_t = 3.878 m, side force −599 N, tilt 25.8 mrad).
#[test]
fn a_compressed_slick_rod_matches_the_beam_column_closed_form() {
    let r = run(|s| s.weight_on_bit_n = 49.5e3);
    within(r.tangency_from_bit_m.unwrap(), 3.878, 0.03, "tangency");
    let rigid = run_on(&rigid_wall(), |s| s.weight_on_bit_n = 49.5e3);
    within(
        rigid.tangency_from_bit_m.unwrap(),
        3.878,
        0.005,
        "tangency on a rigid wall",
    );
    within(r.bit_side_force_n.z, -599.0, 0.03, "side force");
    within(r.bit_tilt_rad.z, 0.0258, 0.03, "tilt");
    // Without the geometric stiffness the load changes nothing: the old model's answer.
    let plain = run(|s| {
        s.weight_on_bit_n = 49.5e3;
        s.geometric_stiffness = false;
    });
    within(
        plain.bit_side_force_n.z,
        -1396.0,
        0.03,
        "side force without geometric stiffness",
    );
}

/// Full-gauge stabilizers: one ~1 m from the bit is a fulcrum (the bit pushed up: builds); a
/// single one at 1.3·L_t a pendulum (drops); three close behind the bit pack the string and
/// press the bit sideways less than either.
#[test]
fn the_classic_trio_builds_drops_and_holds() {
    let full_gauge = |at: Vec<f64>| {
        run(move |s| {
            s.weight_on_bit_n = 0.0;
            s.stabilizer_clearance_m = 0.0;
            s.stabilizers_from_bit_m = at;
        })
    };
    let fulcrum = full_gauge(vec![1.0]);
    let pendulum = full_gauge(vec![1.3 * 4.376]);
    let packed = full_gauge(vec![1.0, 4.0, 10.0]);
    assert!(
        fulcrum.bit_side_force_n.z > 0.0,
        "fulcrum builds: {:?}",
        fulcrum.bit_side_force_n
    );
    assert!(
        pendulum.bit_side_force_n.z < 0.0,
        "pendulum drops: {:?}",
        pendulum.bit_side_force_n
    );
    assert!(
        packed.bit_side_force_n.z.abs() < fulcrum.bit_side_force_n.z.abs()
            && packed.bit_side_force_n.z.abs() < pendulum.bit_side_force_n.z.abs(),
        "packed {:?}, fulcrum {:?}, pendulum {:?}",
        packed.bit_side_force_n,
        fulcrum.bit_side_force_n,
        pendulum.bit_side_force_n
    );
    assert!(packed.bit_tilt_rad.z.abs() < pendulum.bit_tilt_rad.z.abs());
    // The review's pendulum (its own beam solution, on a rigid wall), within 5 %.
    let rigid = |at: Vec<f64>| {
        run_on(&rigid_wall(), move |s| {
            s.weight_on_bit_n = 0.0;
            s.stabilizer_clearance_m = 0.0;
            s.stabilizers_from_bit_m = at;
        })
        .bit_side_force_n
        .z
    };
    within(rigid(vec![5.7]), -1298.0, 0.05, "pendulum at 5.7 m");
    // The fulcrum comes out 5.6 % above the review's +2401 N, the packed string at −214 N
    // against its −373 N (the closed forms above hold to 0.3 %), and neither moves with the mesh.
    let fine = |element_m: f64| {
        run_on(&rigid_wall(), move |s| {
            s.weight_on_bit_n = 0.0;
            s.stabilizer_clearance_m = 0.0;
            s.stabilizers_from_bit_m = vec![1.0];
            s.element_m = element_m;
        })
        .bit_side_force_n
        .z
    };
    within(
        fine(0.025),
        fine(0.05),
        0.002,
        "the fulcrum, mesh-converged",
    );
}

/// More weight on bit lessens a pendulum's drop and strengthens a fulcrum's build.
#[test]
fn weight_on_bit_lessens_the_drop_and_raises_the_build() {
    let with = |at: f64, w: f64| {
        run(move |s| {
            s.weight_on_bit_n = w;
            s.stabilizer_clearance_m = 0.0;
            s.stabilizers_from_bit_m = vec![at];
        })
        .bit_side_force_n
        .z
    };
    let (pendulum0, pendulum1) = (with(5.7, 0.0), with(5.7, 49.5e3));
    let (fulcrum0, fulcrum1) = (with(1.0, 0.0), with(1.0, 49.5e3));
    assert!(
        pendulum0 < pendulum1 && pendulum1 < 0.0,
        "{pendulum0} -> {pendulum1}"
    );
    assert!(
        fulcrum1 > fulcrum0 && fulcrum0 > 0.0,
        "{fulcrum0} -> {fulcrum1}"
    );
    within(pendulum0, -1298.0, 0.05, "pendulum at 0");
    within(pendulum1, -1159.0, 0.05, "pendulum at 49.5 kN");
    within(fulcrum1, 2569.0, 0.05, "fulcrum at 49.5 kN");
}

/// A clamped bit carries a moment: its tilt vanishes, and so does a pinned bit's bound.
#[test]
fn a_clamped_bit_does_not_tilt() {
    let mut p = paper();
    p.bit_rotational_stiffness_n_m_per_rad = 1e12;
    let clamped = run_on(&p, |s| s.weight_on_bit_n = 0.0);
    assert!(
        clamped.bit_tilt_rad.z.abs() < 1e-6,
        "{:?}",
        clamped.bit_tilt_rad
    );
    // The clamped span carries the rod's weight to the bit as a fixed–fixed beam: its side
    // force lies between the pinned bit's and the whole span's weight.
    let pinned = run(|s| s.weight_on_bit_n = 0.0);
    assert!(clamped.bit_side_force_n.z < pinned.bit_side_force_n.z);
}

mod common;

/// `auger statics --json` gives the closed forms, by the names the users read.
#[test]
fn the_statics_command_reports_the_closed_forms_and_refuses_bad_keys() {
    for (w, force, tilt, tangency) in [
        ("0", -1396.0, 0.02285, 4.376),
        ("49500", -599.0, 0.0258, 3.878),
    ] {
        let o = common::auger()
            .args(["statics", "--json", "--preset", "as-printed", "--set"])
            .arg(format!("weight_on_bit_n={w}"))
            .output()
            .unwrap();
        common::assert_ok(&o);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        within(
            v["bit_side_force_n"]["z"].as_f64().unwrap(),
            force,
            0.03,
            "side force",
        );
        assert_eq!(v["bit_side_force_n"]["x"], 0.0);
        within(v["bit_tilt_rad"]["z"].as_f64().unwrap(), tilt, 0.03, "tilt");
        within(
            v["tangency_from_bit_m"].as_f64().unwrap(),
            tangency,
            0.03,
            "tangency",
        );
        assert!(v["first_contact_from_bit_m"].as_f64().unwrap() < tangency);
        assert_eq!(
            v["axial_load_at_bit_n"].as_f64().unwrap(),
            w.parse::<f64>().unwrap()
        );
    }
    let table = common::auger()
        .args(["statics", "--spacing", "4"])
        .output()
        .unwrap();
    common::assert_ok(&table);
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("bit side force") && text.contains("4, 8, 12"),
        "{text}"
    );
    for (kv, field) in [
        ("element_m=0", "element_m = 0"),
        ("weight_on_bit_n=-5", "weight_on_bit_n = -5"),
        ("geometric_stiffness=maybe", "geometric_stiffness = maybe"),
        (
            "stabilizer_positions_from_bit_m=[99]",
            "stabilizer_positions_from_bit_m = 99",
        ),
    ] {
        let o = common::auger()
            .args(["statics", "--set", kv])
            .output()
            .unwrap();
        let err = common::failure_text(&o);
        assert_eq!(err.trim().lines().count(), 1, "{kv}: {err}");
        assert!(err.contains(field), "{kv}: {err}");
    }
}

/// The same restraint holds the bit in the vibration model: a clamped bit's mean tilt over a
/// run (the vibration's share) is a small fraction of a pinned one's.
#[test]
fn the_dynamics_bit_is_restrained_as_the_statics() {
    let mut p = common::short_rod(0.4, 0.1);
    let pinned = common::run_one::<f32>(&p, 1);
    p.bit_rotational_stiffness_n_m_per_rad = 1e12;
    let clamped = common::run_one::<f32>(&p, 1);
    let (a, b) = (pinned.mean_bit_tilt_z_mrad, clamped.mean_bit_tilt_z_mrad);
    assert!(a.abs() > 0.1, "a pinned bit tilts: {a} mrad");
    assert!(
        b.abs() < 0.01 * a.abs(),
        "clamped {b} mrad against pinned {a} mrad"
    );
}

/// The smallest uniform compression at which `k − P·kg` stops being positive definite, by
/// bisection on its factorisation (relative 1e-9).
fn buckling_load(
    k: &auger::low_level::integrate::banded::BandedMatrix,
    kg: &auger::low_level::integrate::banded::BandedMatrix,
    guess: f64,
) -> f64 {
    let stable = |p: f64| k.combine(1.0, kg, -p).factor().is_some();
    let (mut lo, mut hi) = (0.0, guess);
    while stable(hi) {
        hi *= 2.0;
    }
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The rod as the model discretises it (40 cells, clamped at the chuck, held at the hole's
/// centre by the face and free to rotate at the bit) buckles at Euler's clamped–pinned load
/// 2.0457·π²·EI/L², and its lateral frequencies fall with a uniform compression as Galef's
/// column formula ω²(P) = ω²(0)·(1 − P/P_cr) says: exact for pinned ends, and for these
/// clamped–pinned ones within 1 % of ω²(0) (0.506 at half the load, 0.255 at three quarters).
#[test]
fn the_discretised_rod_buckles_at_eulers_load_and_softens_as_the_column_formula_says() {
    use auger::model::rod::{LinearSystem, RodMatrices};
    let p = paper();
    let rod = RodMatrices::new(&p);
    let unit = rod.lateral_geometric_stiffness(&vec![1.0; rod.nodes]);
    let euler =
        2.0457 * std::f64::consts::PI.powi(2) * p.bending_stiffness_n_m2() / p.length_m.powi(2);
    let pcr = buckling_load(&rod.lateral.stiffness, &unit, euler);
    within(pcr, euler, 0.01, "clamped–pinned buckling load");
    let f0 = rod.lateral.natural_frequencies_hz()[0];
    for share in [0.25, 0.5, 0.75] {
        let compressed = LinearSystem {
            mass: rod.lateral.mass.clone(),
            stiffness: rod.lateral.stiffness.combine(1.0, &unit, -share * pcr),
        };
        let f = compressed.natural_frequencies_hz()[0];
        let ratio = (f / f0).powi(2);
        assert!(
            (ratio - (1.0 - share)).abs() < 0.01,
            "ω²/ω²(0) = {ratio} at {share}·P_cr"
        );
    }
}
