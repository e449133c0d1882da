//! A hole shorter than the rod (`hole_depth_m`): the span between the chuck and the hole's
//! mouth meets no wall, in the static equilibrium, in the dynamics and in the BHA statics; a
//! hole as deep as the rod changes nothing.

mod common;

use auger::low_level::cpu::Batch;
use auger::low_level::setup::Tables;
use auger::model::bha::{self, BhaSetup};
use auger::model::buckling::CriticalLoads;
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::model::rod::RodMatrices;
use auger::model::statics;
use auger::{Observables, Params};

/// The paper's rod in a 10 mm clearance, so that a rod in a full-length hole touches the wall
/// within 8 m of the chuck, with a stabilizer at 4 m; observed at each of the 7 nodes within
/// 8.2 m of the chuck (0.6 … 7.8 m) and at 20 m.
fn touching_rod() -> Params {
    let mut p = common::short_rod(1.0, 0.3);
    p.clearance_m = 0.01;
    p.stabilizer_oversize_m = 0.004;
    p.stabilizer_positions_m = Some(vec![4.0]);
    let dl = p.cell_length_m();
    p.measure_points_m = (0..7).map(|i| (i as f64 + 0.5) * dl).collect();
    p.measure_points_m.push(20.0);
    p.validate().unwrap();
    p
}

fn run(p: &Params) -> Observables {
    let tables = Tables::<f32>::new(p);
    let mut batch = Batch::new(&tables, vec![InstanceParams::new(p, 3, 0)]);
    batch.run_with(p.steps(), |_| {});
    batch.observables().remove(0)
}

#[test]
fn the_span_outside_the_hole_meets_no_wall() {
    let full = touching_rod();
    let mut short = full.clone();
    short.hole_depth_m = Some(40.0);
    assert_eq!(Tables::<f32>::new(&short).outside_nodes, 7);
    let (o_full, o_short) = (run(&full), run(&short));
    for (k, (a, b)) in o_full.points.iter().zip(&o_short.points).enumerate() {
        println!(
            "point {} at {:.2} m: full hole contact {:.3}, peak normal {:.0} N; 40 m hole contact {:.3}, peak normal {:.0} N",
            k + 1,
            full.measure_points_m[k],
            a.contact_fraction,
            a.peak_normal_force_n,
            b.contact_fraction,
            b.peak_normal_force_n
        );
    }
    // In the full hole the first 8.2 m touch somewhere (so the test can fail) ...
    assert!(o_full.points[..7].iter().any(|o| o.contact_fraction > 0.1));
    // ... and outside the 40 m hole nothing touches them, the stabilizer at 4 m included.
    for o in &o_short.points[..7] {
        assert_eq!(o.contact_fraction, 0.0);
        assert_eq!(o.peak_normal_force_n, 0.0);
        assert_eq!(o.impacts, 0.0);
    }
    // In the hole the rod still lies on the wall.
    assert!(o_short.points[7].contact_fraction > 0.5);
    assert!(o_short.max_penetration_mm > 0.0);
}

#[test]
fn the_static_span_sags_through_where_the_wall_would_be() {
    let mut p = touching_rod();
    p.hole_depth_m = Some(40.0);
    let rod = RodMatrices::new(&p);
    let inst = InstanceParams::new(&p, 1, 0);
    let hole = HoleShape::straight(rod.nodes);
    let eq = statics::lateral_equilibrium(&p, &rod, &inst, &hole);
    assert_eq!(eq.outside, 7);
    let deepest = (0..7).map(|i| -eq.z[2 * i]).fold(0.0, f64::max);
    println!(
        "the span sags {:.1} mm at most against a {:.0} mm clearance",
        1e3 * deepest,
        1e3 * p.clearance_m
    );
    assert!(deepest > p.clearance_m, "the span would have touched");
    for i in 0..7 {
        assert_eq!(statics::wall_reaction(&inst, i, &eq, &hole), (0.0, 0.0));
    }
    // Past the mouth the rod rests on the wall, which carries its weight there.
    let carried: f64 = (7..p.cells as usize)
        .map(|i| statics::wall_reaction(&inst, i, &eq, &hole).1)
        .sum();
    let weight = p.mass_per_m() * p.gravity_m_s2 * p.length_m;
    println!("the wall carries {carried:.0} N of the rod's {weight:.0} N");
    assert!(carried > 0.5 * weight && carried < weight);
}

#[test]
fn a_hole_as_deep_as_the_rod_changes_nothing() {
    let p = touching_rod();
    let mut same = p.clone();
    same.hole_depth_m = Some(p.length_m);
    assert_eq!(Tables::<f32>::new(&same).outside_nodes, 0);
    assert_eq!(run(&p), run(&same));
    let setup = BhaSetup::of(&p);
    let (a, b) = (
        bha::solve(&p, &setup).unwrap(),
        bha::solve(&same, &setup).unwrap(),
    );
    assert_eq!(a.contacts, b.contacts);
    assert_eq!(a.bit_side_force_n, b.bit_side_force_n);
}

/// The BHA statics' own mesh (5 cm elements, the wall one-sided) holds the printed rod's 8.2 m
/// span below the clamped–pinned Euler load and refuses it, as buckled, above it.
#[test]
fn the_bha_statics_buckle_the_span_at_its_euler_load() {
    let mut p = Params::preset("as-printed").unwrap();
    p.hole_depth_m = Some(40.0);
    let euler = CriticalLoads::of(&p).free_span_euler_n.unwrap();
    let mut setup = BhaSetup::of(&p);
    setup.weight_on_bit_n = 0.97 * euler;
    let r = bha::solve(&p, &setup).unwrap();
    // No contact in the span: every contact is within the hole's 40 m of the bit.
    assert!(!r.contacts.is_empty());
    assert!(r.contacts.iter().all(|c| c.from_bit_m <= 40.0 + 1e-9));
    setup.weight_on_bit_n = 1.03 * euler;
    let e = bha::solve(&p, &setup).unwrap_err().to_string();
    assert!(
        e.contains("weight_on_bit_n") && e.contains("buckles"),
        "{e}"
    );
}

#[test]
fn a_hole_that_holds_no_rod_node_is_refused() {
    let mut p = Params::paper();
    p.hole_depth_m = Some(0.5);
    let e = auger::model::limits::check(&p, false, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("hole_depth_m") && e.contains("0.5"), "{e}");
    p.hole_depth_m = Some(0.61);
    assert!(auger::model::limits::check(&p, false, false).is_ok());
}

/// The printed rod at f = 2.7 with all of the drive's power cutting (ε/σ_c = 1.195: 81 kN) in
/// §3's 40 m hole: its 8.2 m span is past its 58.5 kN Euler load with no wall to hold it, and
/// the beam-column run diverges; the refusal names the buckled span as the likely cause, not
/// the wall.
#[test]
fn a_run_whose_span_buckles_says_so_when_it_diverges() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::auger()
        .args(["simulate", "--backend", "cpu", "--preset", "as-printed"])
        .args(["--hardness", "2.7", "--duration", "1.5"])
        .args(["--set", "settle_s=0.1", "--set", "hole_depth_m=40"])
        .args(["--set", "specific_energy_ratio=1.195", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = common::failure_text(&o);
    assert!(
        err.contains("diverged")
            && err.contains("likely cause: buckling: the compression outside the hole"),
        "{err}"
    );
}

/// The drill-ahead model's rod is in the hole it drills: a hole depth of its own is refused.
#[test]
fn drill_ahead_refuses_a_hole_depth() {
    let dir = tempfile::tempdir().unwrap();
    let o = common::auger()
        .args(["drill-ahead", "--backend", "cpu", "--calibration"])
        .arg(dir.path().join("calibration.json"))
        .args(["--set", "hole_depth_m=40", "--out"])
        .arg(dir.path().join("drill"))
        .output()
        .unwrap();
    let err = common::failure_text(&o);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("--set hole_depth_m=40"), "{err}");
}
