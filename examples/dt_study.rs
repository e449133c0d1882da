//! The Δt-halving study behind the "Time step" figures of docs/guide/safety.md: for each of the paper's cases
//! (f = 4.65, 3.7, 2.7; stabilizers every 4 m and none; 10 s, seed 1) it runs the CPU step at
//! each given Δt and prints, against the next-finer one, the observable that changed most.
//!
//!     cargo run --release --example dt_study -- 0.01 2e-4,1e-4
//!     cargo run --release --example dt_study -- 0.01 5e-5,2.5e-5
//!     cargo run --release --example dt_study -- 0.1 2e-4,1e-4
//!
//!     cargo run --release --example dt_study -- 0.01 5e-5,2.5e-5 f64
//!
//! (arguments: friction_regularisation_m_s, then the steps, coarsest first, then optionally
//! `f64` to step in double precision, which separates the step's error from f32's).

use auger::backend::Engine;
use auger::low_level::cpu::Batch;
use auger::model::instance::InstanceParams;
use auger::observe::Observables;
use auger::Params;

fn named(o: &Observables) -> Vec<(String, f64)> {
    let mut v = vec![
        ("max_radius_any_mm".to_string(), o.max_radius_any_mm),
        ("max_penetration_mm".into(), o.max_penetration_mm),
        ("bit_speed_fluctuation".into(), o.bit_speed_fluctuation),
        ("min_bit_speed_ratio".into(), o.min_bit_speed_ratio),
    ];
    for (k, p) in o.points.iter().enumerate() {
        v.push((format!("p{}_max_radius_mm", k + 1), p.max_radius_mm));
        v.push((
            format!("p{}_radius_variance_mm2", k + 1),
            p.radius_variance_mm2,
        ));
        v.push((
            format!("p{}_peak_axial_velocity_mm_s", k + 1),
            p.peak_axial_velocity_mm_s,
        ));
    }
    v
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(v_reg), Some(steps)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: dt_study V_REG DT1,DT2,... (coarsest first)");
        std::process::exit(2);
    };
    let v_reg: f64 = v_reg.parse().expect("V_REG is a number");
    let double = args.get(3).is_some_and(|a| a == "f64");
    let steps: Vec<f64> = steps
        .split(',')
        .map(|s| s.parse().expect("DT is a number"))
        .collect();
    for f in [4.65, 3.7, 2.7] {
        for spacing in [None, Some(4.0)] {
            let runs: Vec<Vec<(String, f64)>> = steps
                .iter()
                .map(|&dt| {
                    let mut p = Params::paper();
                    (p.hardness_f, p.stabilizer_spacing_m) = (f, spacing);
                    (p.friction_regularisation_m_s, p.dt_s) = (v_reg, dt);
                    let instance = InstanceParams::new(&p, 1, 0);
                    if double {
                        let tables = auger::low_level::setup::Tables::<f64>::new(&p);
                        let mut batch = Batch::new(&tables, vec![instance]);
                        batch.run_with(p.steps(), |_| {});
                        return named(&batch.observables()[0]);
                    }
                    let tables = auger::low_level::setup::Tables::<f32>::new(&p);
                    let o = Engine::cpu(1)
                        .run(&tables, &[instance], &auger::progress::Stage::quiet())
                        .expect("runs");
                    named(&o[0])
                })
                .collect();
            for (w, dts) in runs.windows(2).zip(steps.windows(2)) {
                let (name, change) = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|((n, a), (_, b))| (n, (a - b).abs() / b.abs().max(1e-12)))
                    .max_by(|a, b| a.1.total_cmp(&b.1))
                    .expect("observables");
                println!(
                    "f = {f}, spacing {spacing:?}: Δt {:e} vs {:e}: largest change {name} {:.1} %",
                    dts[0],
                    dts[1],
                    100.0 * change
                );
            }
        }
    }
}
