//! The drill-ahead model's pieces against known answers: the rod forced into a hole of
//! constant curvature bends to it (moment EI·κ), a straight hole's equilibrium is the one-plane
//! solve, and a drill-ahead study is deterministic and independent of the thread count.

use auger::backend::Engine;
use auger::drill::{DrillAhead, HoleCourse};
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::model::rod::RodMatrices;
use auger::model::statics;
use auger::reproduce::field::{drill_ahead, FieldModel};
use auger::Params;

#[test]
fn a_rod_forced_into_a_curved_hole_bends_to_its_curvature() {
    // No gravity and a 1 mm clearance: the hole's centreline z = κy²/2 (radius 500 m) leaves
    // the rod, clamped straight at the chuck, no room but to follow it, and a beam bent to
    // curvature κ carries the moment EI·κ. The same hole turned into the x plane bends x.
    let mut p = Params::paper();
    p.gravity_m_s2 = 0.0;
    p.clearance_m = 1e-3;
    let rod = RodMatrices::new(&p);
    let inst = InstanceParams::new(&p, 1, 0);
    let kappa = 1.0 / 500.0;
    let ei = p.bending_stiffness_n_m2();
    for (plane, hole) in [
        (
            "z",
            HoleShape::along(&rod.node_y, |y| (0.0, 0.5 * kappa * y * y)),
        ),
        (
            "x",
            HoleShape::along(&rod.node_y, |y| (0.5 * kappa * y * y, 0.0)),
        ),
    ] {
        let eq = statics::lateral_equilibrium(&p, &rod, &inst, &hole);
        let u = if plane == "z" { &eq.z } else { &eq.x };
        let other = if plane == "z" { &eq.x } else { &eq.z };
        let n = rod.nodes;
        let mut worst: f64 = 0.0;
        // The middle half of the rod, away from the chuck's and the face's boundary layers.
        for i in n / 4..3 * n / 4 {
            let curvature = (u[2 * i + 3] - u[2 * i + 1]) / (rod.node_y[i + 1] - rod.node_y[i]);
            worst = worst.max((ei * curvature - ei * kappa).abs() / (ei * kappa));
        }
        println!(
            "{plane}: EI·κ = {:.1} N·m, worst interior moment error {:.2} %",
            ei * kappa,
            100.0 * worst
        );
        assert!(worst < 0.05, "{plane}: moment off EI·κ by {worst}");
        assert!(
            other.iter().all(|&v| v.abs() < 1e-12),
            "{plane}: the other plane moved"
        );
        // The bit sits at the hole's end, where the face holds it.
        let end = 0.5 * kappa * p.length_m * p.length_m;
        assert!(
            (u[2 * (n - 1)] - end).abs() < 1e-3,
            "{plane}: bit at {} against {end}",
            u[2 * (n - 1)]
        );
    }
}

/// The field's stated setup (`reproduce::field::drill_ahead`), shortened.
fn study(holes: u32) -> DrillAhead {
    let model = FieldModel {
        max_sections: 6,
        holes,
        duration_s: 0.6,
        settle_s: 0.3,
        seed: 11,
        steps_per_section: 3,
        course: Default::default(),
        tilt_weight: auger::drill::steering::TiltWeight::Fixed(1.0),
        first_stabilizer_m: None,
    };
    drill_ahead(&model, 0.05)
}

#[test]
fn a_drill_ahead_study_is_deterministic_and_thread_count_independent() {
    let mut rod = Params::paper();
    rod.incline_deg = 0.0;
    rod.hardness_f = 2.5;
    let layouts = [Some(4.0), None];
    let json = |engine: &Engine| {
        let groups = study(3)
            .run(engine, &rod, &layouts, &auger::progress::Quiet)
            .unwrap();
        serde_json::to_string(&groups).unwrap()
    };
    let one = json(&Engine::cpu(1));
    assert_eq!(one, json(&Engine::cpu(1)), "two runs differ");
    assert_eq!(one, json(&Engine::cpu(2)), "1 and 2 threads differ");
    // The holes curve (the rod's weight and the coal steer them) and differ from hole to hole.
    let groups = study(3)
        .run(&Engine::cpu(0), &rod, &layouts, &auger::progress::Quiet)
        .unwrap();
    let ends: Vec<f64> = groups[1]
        .holes
        .iter()
        .map(|h| *h.path.z.offset_m.last().unwrap())
        .collect();
    println!("hole ends (z): {ends:?}");
    assert!(ends.iter().all(|z| z.abs() > 1e-4));
    assert!(ends.windows(2).all(|w| w[0] != w[1]));
}

#[test]
fn bad_drill_ahead_settings_are_refused_by_name() {
    let mut s = study(1);
    s.steering.steerability = -1.0;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("steering.steerability"), "{e}");
    let mut s = study(1);
    s.steps_per_section = 0;
    let e = s.validate().unwrap_err().to_string();
    assert!(e.contains("steps_per_section"), "{e}");
    let mut s = study(1);
    s.seam.thickness_low_m = 0.5;
    s.seam.thickness_high_m = 0.52;
    let rod = Params::paper();
    let e = s
        .run(&Engine::cpu(1), &rod, &[None], &auger::progress::Quiet)
        .unwrap_err()
        .to_string();
    assert!(e.contains("seam"), "{e}");
}

#[test]
fn each_rod_runs_in_its_own_hole_whatever_batch_it_lands_in() {
    // 40 rods, each in a hole of its own curvature: spread over several CPU batches, each
    // gives the bits it gives alone, so the holes follow their instances through the batching.
    let mut p = Params::paper();
    p.length_m = 12.0;
    p.cells = 10;
    p.measure_points_m = vec![6.0];
    p.duration_s = 0.3;
    p.settle_s = 0.1;
    let tables = auger::low_level::setup::Tables::<f32>::new(&p);
    let params: Vec<InstanceParams> = (0..40).map(|k| InstanceParams::new(&p, 9, k)).collect();
    let holes: Vec<HoleShape> = (0..40)
        .map(|k| {
            let kappa = (k as f64 - 20.0) * 2e-4;
            HoleShape::along(&tables.rod.node_y, |y| {
                (0.3 * kappa * y * y, 0.5 * kappa * y * y)
            })
        })
        .collect();
    assert!(
        auger::backend::engine::cpu_lanes(40, 2) < 40,
        "one batch would test nothing"
    );
    let together = Engine::cpu(2)
        .run_in_holes(&tables, &params, &holes, &auger::progress::Stage::quiet())
        .unwrap();
    for k in [0usize, 17, 39] {
        let alone = Engine::cpu(1)
            .run_in_holes(
                &tables,
                &params[k..k + 1],
                &holes[k..k + 1],
                &auger::progress::Stage::quiet(),
            )
            .unwrap();
        assert_eq!(alone[0], together[k], "rod {k}");
    }
    // And the holes matter: the straightest and the most curved differ.
    assert_ne!(
        together[20].mean_bit_tilt_z_mrad,
        together[39].mean_bit_tilt_z_mrad
    );
}

#[test]
fn an_up_dip_hole_lifts_the_rods_weight_along_its_incline() {
    // Up the 8° dip the feed lifts the rod and bit: each section's weight along the hole is
    // the engine's own axial gravity loads summed over the rod's nodes (their masses, the
    // bit's too), and a level hole along the strike has none.
    let rod = Params::paper();
    let mut up = study(2);
    up.seam.course = HoleCourse::UpDip;
    let groups = unstabilized(&up, &rod);
    for hole in &groups[0].holes {
        for s in &hole.sections {
            let p = up.rod(&rod, s.rod_length_m).unwrap();
            assert_eq!(p.incline_deg, 8.0);
            let (_, axial) = statics::gravity_loads(&p, &RodMatrices::new(&p));
            let lifted: f64 = -axial.iter().sum::<f64>();
            assert!(
                (s.weight_along_n - lifted).abs() < 1e-9 * lifted,
                "{} N against the engine's {lifted} N at {} m",
                s.weight_along_n,
                s.rod_length_m
            );
        }
    }
    let level = unstabilized(&study(1), &rod);
    assert!(level[0].holes[0]
        .sections
        .iter()
        .all(|s| s.weight_along_n == 0.0));
}

/// `study`'s holes without stabilizers, on the CPU, quietly.
fn unstabilized(study: &DrillAhead, rod: &Params) -> Vec<auger::drill::DrillGroup> {
    study
        .run(&Engine::cpu(0), rod, &[None], &auger::progress::Quiet)
        .unwrap()
}
