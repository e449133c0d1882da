//! One lateral plane's sweeps (`integrate_system` on the beam's tables) alone, timed at a chosen
//! SIMD width: the per-DOF cost of docs/PERFORMANCE.md ("The sweeps' windows in registers")
//! without the rest of the step. The plane starts from a spread of small displacements with no
//! force, so its state stays finite over any number of steps; the best of ten timed runs is
//! printed.
//!
//!     cargo run --release --example lateral_sweep -- [avx512|avx2|baseline] [LANES] [STEPS]

use std::time::Instant;

use auger::low_level::bench::bench_params;
use auger::low_level::integrate::system::{
    integrate_system, ForceRows, History, Scheme, StepOutputs,
};
use auger::low_level::setup::Tables;
use auger::low_level::simd::{chosen_width, limit_width, Width};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let width: Width = args.first().map_or(Ok(Width::Avx512), |a| a.parse())?;
    let number = |k: usize, default: usize| -> Result<usize, std::num::ParseIntError> {
        args.get(k).map_or(Ok(default), |a| a.parse())
    };
    let (lanes, steps) = (number(1, 128)?, number(2, 2000)?);
    limit_width(width);
    let p = bench_params(40, 200)?;
    let tables = Tables::<f32>::new(&p);
    let plane = &tables.lateral;
    let dofs = plane.mass.len();
    let initial: Vec<f32> = (0..dofs * lanes)
        .map(|k| ((k * 7919) % 1000) as f32 * 1e-6)
        .collect();
    let mut history = History::at_rest(initial, tables.integrator);
    let force = vec![0.0f32; dofs * lanes];
    let mut pivoted = Vec::new();
    let scheme = Scheme {
        integrator: tables.integrator,
        dt: tables.dt,
        damping: tables.damping,
    };
    let mut best = f64::MAX;
    for _ in 0..10 {
        let start = Instant::now();
        for _ in 0..steps {
            integrate_system(
                &mut history,
                plane,
                ForceRows {
                    rows: &force,
                    every: 1,
                },
                &mut pivoted,
                StepOutputs {
                    velocity: None,
                    increments: None,
                },
                None,
                None,
                scheme,
                lanes,
            );
        }
        let ns = start.elapsed().as_secs_f64() * 1e9 / (steps * dofs * lanes) as f64;
        best = best.min(ns);
    }
    println!(
        "{:?} (asked {width:?}), one plane of {dofs} DOFs × {lanes} lanes, one core: {best:.3} ns per DOF and lane, {:.1} ns per plane and instance-step",
        chosen_width(),
        best * dofs as f64
    );
    Ok(())
}
