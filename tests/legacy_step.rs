//! `geometric_stiffness = false` with `implicit_friction = false` is the model before the axial
//! load's geometric stiffness and the implicit friction entered the step: the same instances
//! give the same bits as that build did. The golden file was
//! written by the build before the change (commit 3ecf8a5) with AUGER_WRITE_GOLDEN=1; it holds
//! every observable of twelve instances, straight and curved holes, with and without
//! stabilizers, as the f64 text of their f32 accumulators.

use auger::backend::Engine;
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::setup::Tables;
use auger::Params;

const GOLDEN: &str = "tests/golden/legacy_step.json";

fn legacy_params() -> Params {
    let mut p = Params::paper();
    p.length_m = 16.0;
    p.cells = 16;
    p.duration_s = 0.6;
    p.settle_s = 0.2;
    p.measure_points_m = vec![4.0, 12.0];
    p.set("geometric_stiffness", "false").unwrap();
    p.set("implicit_friction", "false").unwrap();
    p.validate().unwrap();
    p
}

fn run_cases() -> String {
    let base = legacy_params();
    let tables = Tables::<f32>::new(&base);
    let mut params = vec![];
    let mut holes = vec![];
    for k in 0..12u32 {
        let mut p = base.clone();
        p.hardness_f = [4.65, 3.7, 2.7][k as usize % 3];
        p.stabilizer_spacing_m = if k % 2 == 0 { Some(4.0) } else { None };
        p.validate().unwrap();
        params.push(InstanceParams::new(&p, 11, k));
        holes.push(if k % 4 >= 2 {
            HoleShape::along(&tables.rod.node_y, |y| {
                (0.01 * (y / 3.0).sin(), 0.012 * (y / 2.0).cos() - 0.012)
            })
        } else {
            HoleShape::straight(tables.nodes)
        });
    }
    let observed = Engine::cpu(1)
        .run_in_holes(&tables, &params, &holes, &|_| {})
        .unwrap();
    serde_json::to_string_pretty(&observed).unwrap() + "\n"
}

#[test]
fn without_geometric_stiffness_the_step_gives_the_earlier_builds_bits() {
    let now = run_cases();
    if std::env::var_os("AUGER_WRITE_GOLDEN").is_some() {
        std::fs::write(GOLDEN, &now).unwrap();
        return;
    }
    let golden = std::fs::read_to_string(GOLDEN).expect("the golden file is in the repository");
    if golden != now {
        let first = golden
            .lines()
            .zip(now.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b);
        panic!("the legacy step's bits changed; first difference: {first:?}");
    }
}
