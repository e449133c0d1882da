//! One CPU batch of the bench rod, stepped a given number of times and nothing else: the
//! program `benches/traffic.py` runs under valgrind's DHAT, which counts every byte the step
//! reads and writes in each heap block (the batch's state and scratch, the rod's shared tables).
//!
//!     cargo run --release --example traffic -- LANES STEPS CELLS

use auger::backend::cpu::Batch;
use auger::bench::{bench_instances, bench_params};
use auger::setup::Tables;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<u32> = std::env::args()
        .skip(1)
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let [lanes, steps, cells] = args[..] else {
        return Err("usage: traffic LANES STEPS CELLS".into());
    };
    let p = bench_params(cells, steps.max(2))?;
    let tables = Tables::<f32>::new(&p);
    let mut batch = Batch::new(&tables, bench_instances(&p, lanes));
    batch.run_with(steps, |_| {});
    std::hint::black_box(batch.observables());
    Ok(())
}
