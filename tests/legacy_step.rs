//! The `as-printed` preset (Table 1's printed G) with `bit_law = rate`,
//! `geometric_stiffness = false` and `implicit_friction = false` is the model before steel's G,
//! the depth-of-cut law, the axial load's geometric stiffness and the implicit friction entered
//! the step: the same instances
//! give the same trajectories as that build did: every maximum and count to the bit, and the
//! running means and variances, Kahan-compensated since, within 10⁻⁴. The golden file was
//! written by the build before the change (commit 3ecf8a5) with AUGER_WRITE_GOLDEN=1; it holds
//! every observable of twelve instances, straight and curved holes, with and without
//! stabilizers, as the f64 text of their f32 accumulators.

use auger::backend::Engine;
use auger::low_level::setup::Tables;
use auger::model::hole::HoleShape;
use auger::model::instance::InstanceParams;
use auger::Params;

const GOLDEN: &str = "tests/golden/legacy_step.json";

fn legacy_params() -> Params {
    let mut p = Params::preset("as-printed").unwrap();
    p.set("bit_law", "rate").unwrap();
    p.specific_energy_ratio = 1.195;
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
        .run_in_holes(&tables, &params, &holes, &auger::progress::Stage::quiet())
        .unwrap();
    serde_json::to_string_pretty(&observed).unwrap() + "\n"
}

/// The running means and variances (the compensated sums since, so their last digits moved);
/// everything else, maxima and counts, is read off the trajectory step by step and must keep
/// every bit.
const RUNNING_SUMS: &[&str] = &[
    "mean_radius_mm",
    "radius_variance_mm2",
    "bit_speed_fluctuation",
    "mean_feed_friction_n",
    "mean_total_normal_force_n",
    "mean_bit_offset_x_mm",
    "mean_bit_offset_z_mm",
    "mean_bit_tilt_x_mrad",
    "mean_bit_tilt_z_mrad",
];

/// Each numeric leaf of `v` by its path.
fn leaves(v: &serde_json::Value, path: String, out: &mut Vec<(String, f64)>) {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                leaves(x, format!("{path}.{k}"), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, format!("{path}[{i}]"), out);
            }
        }
        serde_json::Value::Number(n) => out.push((path, n.as_f64().unwrap())),
        _ => {}
    }
}

#[test]
fn without_geometric_stiffness_the_step_gives_the_earlier_builds_bits() {
    let now = run_cases();
    if std::env::var_os("AUGER_WRITE_GOLDEN").is_some() {
        std::fs::write(GOLDEN, &now).unwrap();
        return;
    }
    let golden = std::fs::read_to_string(GOLDEN).expect("the golden file is in the repository");
    let (mut want, mut got) = (vec![], vec![]);
    leaves(
        &serde_json::from_str(&golden).unwrap(),
        String::new(),
        &mut want,
    );
    leaves(
        &serde_json::from_str(&now).unwrap(),
        String::new(),
        &mut got,
    );
    assert_eq!(want.len(), got.len(), "the same observables");
    let mut worst_sum = 0.0f64;
    for ((path, w), (path_now, g)) in want.iter().zip(&got) {
        assert_eq!(path, path_now);
        let field = path.rsplit('.').next().unwrap();
        if RUNNING_SUMS.contains(&field) {
            // 2 000 observed steps: the plain f32 sum's own rounding is of this order.
            let rel = (w - g).abs() / w.abs().max(1e-9);
            worst_sum = worst_sum.max(rel);
            assert!(rel < 1e-4, "{path}: {w} then, {g} now ({rel:.1e})");
        } else {
            assert_eq!(w, g, "{path}: the legacy step's bits changed");
        }
    }
    println!("maxima and counts bit for bit; running sums within {worst_sum:.1e}");
}
