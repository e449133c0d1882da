//! One CPU batch of the bench rod stepped on one core at a chosen SIMD width, timed: the
//! per-width rows and pass-by-pass profiles of docs/PERFORMANCE.md. Under AVX-512 the sweeps'
//! block is `WIDE_BLOCK` (src/integrate/system.rs), the 64 lanes of `lanes::F32x64`, checked at
//! compile time: another width needs another block type, not just another constant.
//!
//!     cargo run --release --example step_width -- [avx512|avx2|baseline] [LANES] [STEPS] [CELLS] [passes]
//!
//! With `passes`, a second batch of the same rods is stepped again with a timer read as each pass
//! of the step ends (`Batch::step_marking`): the per-pass profile of docs/PERFORMANCE.md, in ns per
//! instance-step (the timer's own reads, one per pass and step of the whole batch, cost under
//! 0.5 ns per instance-step at 128 lanes).

use std::time::Instant;

use auger::low_level::bench::{bench_instances, bench_params};
use auger::low_level::cpu::{Batch, Pass};
use auger::low_level::setup::Tables;
use auger::low_level::simd::{chosen_width, limit_width, Width};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let width: Width = args.first().map_or(Ok(Width::Avx512), |a| a.parse())?;
    let number = |k: usize, default: u32| -> Result<u32, std::num::ParseIntError> {
        args.get(k).map_or(Ok(default), |a| a.parse())
    };
    let (lanes, steps, cells) = (number(1, 128)?, number(2, 2000)?, number(3, 40)?);
    limit_width(width);
    let p = bench_params(cells, steps.max(2))?;
    let tables = Tables::<f32>::new(&p);
    let mut batch = Batch::new(&tables, bench_instances(&p, lanes));
    let start = Instant::now();
    for _ in 0..steps {
        batch.step();
    }
    let wall = start.elapsed().as_secs_f64();
    let rate = lanes as f64 * steps as f64 / wall;
    println!(
        "{:?} (asked {width:?}), {lanes} lanes × {cells} cells × {steps} steps, one core: {rate:.3e} instance-steps/s",
        chosen_width()
    );
    if args.get(4).map(String::as_str) == Some("passes") {
        let mut batch = Batch::new(&tables, bench_instances(&p, lanes));
        let mut spent = [0.0f64; Pass::ALL.len()];
        let mut last = Instant::now();
        for _ in 0..steps {
            batch.step_marking(&mut |pass| {
                let now = Instant::now();
                spent[pass as usize] += (now - last).as_secs_f64();
                last = now;
            });
        }
        let total: f64 = spent.iter().sum();
        for (pass, s) in Pass::ALL.iter().zip(spent) {
            println!(
                "  {:<16} {:7.1} ns per instance-step  {:5.1} %",
                format!("{pass:?}"),
                s * 1e9 / (lanes as f64 * steps as f64),
                100.0 * s / total
            );
        }
    }
    Ok(())
}
