//! One CPU batch of the bench rod, stepped a given number of times and nothing else: the
//! program `benches/traffic.py` and tests/traffic.rs run under valgrind's DHAT, which counts
//! every byte the step reads and writes in each heap block (the batch's state and scratch, the
//! rod's shared tables).
//!
//!     cargo run --release --example traffic -- LANES STEPS CELLS [houbolt|newmark] [geometric]

use auger::low_level::bench::{bench_instances, bench_params};
use auger::low_level::cpu::Batch;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::setup::Tables;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: traffic LANES STEPS CELLS [houbolt|newmark] [geometric]";
    let [lanes, steps, cells] = match &args[..args.len().min(3)] {
        [a, b, c] => [a.parse::<u32>()?, b.parse()?, c.parse()?],
        _ => return Err(usage.into()),
    };
    let mut p = bench_params(cells, steps.max(2))?;
    p.integrator = match args.get(3).map(String::as_str) {
        None | Some("houbolt") => Integrator::Houbolt,
        Some("newmark") => Integrator::Newmark,
        Some(other) => return Err(format!("integrator {other:?}: {usage}").into()),
    };
    p.geometric_stiffness = match args.get(4).map(String::as_str) {
        None => false,
        Some("geometric") => true,
        Some(other) => return Err(format!("{other:?}: {usage}").into()),
    };
    let tables = Tables::<f32>::new(&p);
    let mut batch = Batch::new(&tables, bench_instances(&p, lanes));
    batch.run_with(steps, |_| {});
    std::hint::black_box(batch.observables());
    Ok(())
}
