//! The wall friction's stiff slopes, taken implicitly after the solves (src/backend/cpu/batch/
//! friction_correction.rs, `friction_correction` in shaders/step.wgsl), on the two rods whose
//! bursts the paper's step overstated, f = 4.65 without stabilizers:
//! - instance 42 of the convergence study (sweeps/convergence.toml): with the lateral slope
//!   explicit its largest radius 4 m from the drive was 30.82 mm at Δt = 2·10⁻⁴ s against
//!   25.98 mm at Δt/4;
//! - `auger simulate --seed 28`: with only the lateral slope implicit it whirled at Δt (91.7 mm,
//!   96 impacts) and not at Δt/4 (42.1 mm, none), through the friction's cross slopes between
//!   the circumferential and the axial slip.
//!
//! And what the lateral correction's node-local gain leans on: a force at a wall node moves its
//! neighbours by little against itself.

mod common;

use auger::backend::Engine;
use auger::low_level::cpu::Batch;
use auger::low_level::setup::Tables;
use auger::model::instance::InstanceParams;
use auger::observe::Observables;
use auger::progress::Stage;
use auger::sweep::SweepPlan;

const ROD: u32 = 42;

fn rod_at(engine: &Engine, dt: f64) -> Observables {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/sweeps/convergence.toml"
    ))
    .unwrap();
    let plan =
        SweepPlan::new(auger::sweep::schema::parse(&text, "convergence.toml").unwrap()).unwrap();
    let (mut p, _) = plan.instance(ROD).unwrap();
    assert_eq!((p.hardness_f, p.stabilizer_spacing_m), (4.65, None));
    p.dt_s = dt;
    let (seed, key) = plan.noise_key(ROD);
    let tables = Tables::<f32>::new(&p);
    let mut out = engine
        .run(
            &tables,
            &[InstanceParams::new(&p, seed, key)],
            &Stage::quiet(),
        )
        .unwrap();
    out.remove(0)
}

/// `auger simulate --seed 28`'s rod at step `dt`: its largest radius over the measuring points
/// and its impacts there.
fn seed_28_at(engine: &Engine, dt: f64) -> (f64, f64) {
    let mut p = auger::Params::paper();
    p.dt_s = dt;
    let tables = Tables::<f32>::new(&p);
    let out = engine
        .run(&tables, &[InstanceParams::new(&p, 28, 0)], &Stage::quiet())
        .unwrap();
    let points = &out[0].points;
    (
        points.iter().map(|q| q.max_radius_mm).fold(0.0, f64::max),
        points.iter().map(|q| q.impacts).sum(),
    )
}

fn the_whirl_is_gone_at_the_papers_step(engine: &Engine, what: &str) {
    let (coarse, impacts) = seed_28_at(engine, 2e-4);
    let (fine, fine_impacts) = seed_28_at(engine, 5e-5);
    println!(
        "{what}: seed 28's largest radius {coarse:.2} mm ({impacts} impacts) at 2e-4 s, {fine:.2} mm ({fine_impacts}) at 5e-5 s"
    );
    assert!(
        coarse < 1.25 * fine,
        "{what}: {coarse} mm at 2e-4 s against {fine} mm at 5e-5 s"
    );
}

#[test]
fn seed_28_does_not_whirl_at_the_papers_step_on_the_cpu() {
    the_whirl_is_gone_at_the_papers_step(&Engine::cpu(0), "cpu");
}

#[test]
fn seed_28_does_not_whirl_at_the_papers_step_on_the_gpu() {
    let Some(gpu) = common::gpu_or_skip("seed_28_does_not_whirl_at_the_papers_step_on_the_gpu")
    else {
        return;
    };
    the_whirl_is_gone_at_the_papers_step(&Engine::Gpu(Box::new(gpu)), "gpu");
}

fn the_burst_is_the_same_at_the_papers_step_and_a_quarter_of_it(engine: &Engine, what: &str) {
    let coarse = rod_at(engine, 2e-4).points[0].max_radius_mm;
    let fine = rod_at(engine, 5e-5).points[0].max_radius_mm;
    println!("{what}: largest radius 4 m from the drive {coarse:.3} mm at 2e-4 s, {fine:.3} mm at 5e-5 s");
    assert!(
        (coarse - fine).abs() < 1.0,
        "{what}: {coarse} mm at 2e-4 s against {fine} mm at 5e-5 s"
    );
}

#[test]
fn instance_42_has_no_step_burst_on_the_cpu() {
    the_burst_is_the_same_at_the_papers_step_and_a_quarter_of_it(&Engine::cpu(0), "cpu");
}

#[test]
fn instance_42_has_no_step_burst_on_the_gpu() {
    let Some(gpu) = common::gpu_or_skip("instance_42_has_no_step_burst_on_the_gpu") else {
        return;
    };
    the_burst_is_the_same_at_the_papers_step_and_a_quarter_of_it(
        &Engine::Gpu(Box::new(gpu)),
        "gpu",
    );
}

/// What the correction leans on (docs/VALIDATION.md, "The lateral friction, implicit"): each
/// node's force change is found from its own response A⁻¹(w, w) alone, which holds where the
/// mass dominates the lateral planes' effective matrix: at the paper's step a force at a wall
/// node of steel's rod moves its neighbours' w by at most 5.5·10⁻² of its own (next to the
/// drive; 2.9·10⁻² mid-rod). The table's
/// self-compliances are the diagonal of the inverse, found here column by column from the f64
/// factor.
#[test]
fn a_lateral_force_moves_its_neighbours_by_under_six_percent_of_itself() {
    let p = auger::Params::paper();
    let t = Tables::<f64>::new(&p);
    let n = t.lateral.mass.len();
    let (mut worst, mut at, mut interior) = (0.0f64, 0, 0.0f64);
    // The wall's nodes (the bit's has no contact).
    for j in 0..p.cells as usize {
        let mut e = vec![0.0; n];
        e[2 * j] = 1.0;
        let column = t.lateral.factor.solve_one(&e);
        let own = column[2 * j];
        assert!(
            (own - t.lateral.self_compliance[2 * j]).abs() <= 1e-12 * own.abs(),
            "node {j}: {own} against {}",
            t.lateral.self_compliance[2 * j]
        );
        for k in [2 * j as isize - 2, 2 * j as isize + 2] {
            if let Some(&neighbour) = usize::try_from(k).ok().and_then(|k| column.get(k)) {
                let share = (neighbour / own).abs();
                if share > worst {
                    (worst, at) = (share, j);
                }
                if j == n / 4 {
                    interior = interior.max(share);
                }
            }
        }
    }
    println!(
        "neighbour response: {interior:.2e} of the node's own mid-rod, {worst:.2e} at node {at} of {}; A⁻¹(w, w) mid-rod {:.3e} m/N",
        p.cells,
        t.lateral.self_compliance[2 * (p.cells as usize / 2)]
    );
    // Steel's rod: 2.9 % mid-rod, 5.5 % at the chuck's node.
    assert!(worst < 6e-2, "{worst} at node {at}");
    // The stiffness test's summed compliance (friction_correction.rs `STIFF_SLOPE`), mid-rod.
    let mid = p.cells as usize / 2;
    let radius = p.rod_diameter_m / 2.0;
    let summed = t.lateral.self_compliance[2 * mid]
        + radius * radius * t.torsion.self_compliance[mid]
        + t.axial.self_compliance[mid];
    println!(
        "summed self-compliance mid-rod {summed:.3e} m/N (torsion r²·A⁻¹ {:.3e}, axial {:.3e})",
        radius * radius * t.torsion.self_compliance[mid],
        t.axial.self_compliance[mid]
    );
    assert!((3e-9..8e-9).contains(&summed), "{summed}");
    // The torsion's neighbours answer a node's moment far more than the planes' (its inertia is
    // small against its stiffness): why the chains' changes are solved with their factors, not
    // applied to their node alone.
    let nt = t.torsion.mass.len();
    let mut torsion_worst = 0.0f64;
    for j in 0..p.cells as usize {
        let mut e = vec![0.0; nt];
        e[j] = 1.0;
        let column = t.torsion.factor.solve_one(&e);
        for k in [j.wrapping_sub(1), j + 1] {
            if let Some(&neighbour) = column.get(k) {
                torsion_worst = torsion_worst.max((neighbour / column[j]).abs());
            }
        }
    }
    println!("torsion: a neighbour answers at most {torsion_worst:.2e} of the node's own");
    assert!((0.05..0.2).contains(&torsion_worst), "{torsion_worst}");
}

/// The correction solves only the blocks of lanes with a stiff node, and every lane's result is
/// its own: seed 28 (which sticks, so its block is corrected) and a lane of another block give
/// the same bits in a batch of 40 as alone.
#[test]
fn a_lane_gets_the_same_bits_alone_and_beside_a_sticking_rod() {
    let p = common::short_rod(1.5, 0.5);
    let tables = Tables::<f32>::new(&p);
    let seeds: Vec<u64> = (0..40)
        .map(|l| if l == 21 { 28 } else { 1000 + l })
        .collect();
    let mut batch = Batch::new(
        &tables,
        seeds
            .iter()
            .map(|&s| InstanceParams::new(&p, s, 0))
            .collect(),
    );
    batch.run_with(p.steps(), |_| {});
    let together = batch.observables();
    for lane in [21, 3] {
        let alone = common::run_one::<f32>(&p, seeds[lane]);
        assert_eq!(together[lane], alone, "lane {lane} (seed {})", seeds[lane]);
    }
}
