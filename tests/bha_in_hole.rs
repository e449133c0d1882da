//! The BHA statics in a curved hole (`bha::in_hole`, the drill-ahead model's statics): both
//! planes coupled through each contact's direction. Checked against what must hold whatever the
//! solver: without gravity a hole bent in any plane gives the same rod turned into that plane; a
//! hole curved by a hair (10⁻¹⁵ m⁻¹: the face's spring turns the bit's 5·10⁻¹⁴ m off the line into
//! 10⁻⁵ N) gives the straight hole's equilibrium (the one-plane solve `auger
//! statics` runs); the answer does not move with the mesh.

use auger::model::bha::{in_hole, solve, BhaSetup, Centreline, InHole};
use auger::Params;

/// A 10 m paper rod as printed (its softer tube meets the wall in the bent holes below) under
/// 49.5 kN with stabilizers 0.77 m and 2.27 m from the bit.
fn setup(p: &Params) -> BhaSetup {
    BhaSetup {
        weight_on_bit_n: 49.5e3,
        stabilizers_from_bit_m: vec![0.77, 2.27],
        ..BhaSetup::of(p)
    }
}

fn rod() -> Params {
    let mut p = Params::preset("as-printed").unwrap();
    p.length_m = 10.0;
    p.cells = 8;
    p.measure_points_m = vec![5.0];
    p
}

/// A hole that bends with curvature `kappa` (1/m) in the plane at `angle` from x towards z,
/// starting at the chuck along the design line.
fn bent(p: &Params, setup: &BhaSetup, kappa: f64, angle: f64) -> InHole {
    let (c, s) = (angle.cos(), angle.sin());
    let offset = move |y: f64| {
        let d = 0.5 * kappa * y * y;
        (c * d, s * d)
    };
    let slope = kappa * p.length_m;
    let hole = Centreline {
        offset: &offset,
        slope_at_bit: (c * slope, s * slope),
    };
    in_hole(p, setup, &hole).unwrap()
}

fn close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1e-9),
        "{what}: {got} against {want}"
    );
}

#[test]
fn without_gravity_a_hole_bent_in_any_plane_gives_the_same_rod_turned() {
    let mut p = rod();
    p.gravity_m_s2 = 0.0;
    let s = setup(&p);
    // 2 mm/m²: the bit's end of the hole 0.1 m off the design line, twice the clearance, so the
    // rod meets the wall and both stabilizers.
    let kappa = 2e-3;
    let flat = bent(&p, &s, kappa, 0.0);
    assert!(
        flat.contacts.len() >= 3,
        "the rod should touch: {:?}",
        flat.contacts
    );
    let [(wx, wz), (px, pz)] = flat.bit();
    assert!(
        wz.abs() < 1e-15 && pz.abs() < 1e-15,
        "nothing loads z: {wz}, {pz}"
    );
    for angle in [0.4f64, std::f64::consts::FRAC_PI_2, 2.5] {
        let turned = bent(&p, &s, kappa, angle);
        let (c, sn) = (angle.cos(), angle.sin());
        let [(tx, tz), (qx, qz)] = turned.bit();
        close(tx, c * wx, 1e-6 + 1e-6 / c.abs().max(1e-3), "bit offset x");
        close(tz, sn * wx, 1e-6, "bit offset z");
        close(qz, sn * px, 1e-6, "bit rotation z");
        close(qx * sn, qz * c, 1e-6, "bit rotation in the plane");
        assert_eq!(turned.contacts.len(), flat.contacts.len(), "at {angle} rad");
        for (a, b) in turned.contacts.iter().zip(&flat.contacts) {
            assert_eq!(a.0, b.0);
            let along = a.1.x * c + a.1.z * sn;
            close(along, b.1.x, 1e-4, "contact force in the plane");
            // Directions settle to 1e-9 rad: a 1e8 N/m stabilizer turns that into ~5e-3 N.
            let across = a.1.z * c - a.1.x * sn;
            assert!(
                across.abs() <= 1e-4 * b.1.x.abs() + 1e-6,
                "across {across} of {:?} at {angle} rad",
                b.1
            );
        }
    }
}

#[test]
fn a_hole_curved_by_a_hair_gives_the_straight_holes_equilibrium() {
    let p = rod();
    let s = setup(&p);
    let straight = solve(&p, &s).unwrap();
    for angle in [0.0, 1.0] {
        let hair = bent(&p, &s, 1e-15, angle);
        let [(_, wz), (_, pz)] = hair.bit();
        close(
            p.face_lateral_stiffness_n_per_m * wz,
            straight.bit_side_force_n.z,
            1e-6,
            "side force",
        );
        close(pz, straight.bit_tilt_rad.z, 1e-6, "tilt");
        assert_eq!(hair.contacts.len(), straight.contacts.len());
        for (a, b) in hair.contacts.iter().zip(&straight.contacts) {
            assert_eq!(a.0, b.from_bit_m);
            close(a.1.z, b.force_z_n, 1e-5, "contact force");
        }
    }
}

#[test]
fn the_curved_holes_bit_does_not_move_with_the_mesh() {
    let p = rod();
    let bit = |element_m: f64| {
        let s = BhaSetup {
            element_m,
            ..setup(&p)
        };
        let eq = bent(&p, &s, 1e-3, 0.3);
        let [(wx, wz), (px, pz)] = eq.bit();
        [
            p.face_lateral_stiffness_n_per_m * wx,
            p.face_lateral_stiffness_n_per_m * wz,
            px,
            pz,
        ]
    };
    let (coarse, fine) = (bit(0.05), bit(0.025));
    let scale = [
        coarse[0].abs().max(coarse[1].abs()),
        coarse[2].abs().max(coarse[3].abs()),
    ];
    for k in 0..4 {
        let d = (coarse[k] - fine[k]).abs() / scale[k / 2];
        assert!(
            d < 0.01,
            "entry {k}: {} at 5 cm, {} at 2.5 cm",
            coarse[k],
            fine[k]
        );
    }
}
