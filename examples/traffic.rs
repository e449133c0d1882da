//! One CPU batch of the bench rod, stepped a given number of times and nothing else: the
//! program `benches/traffic.py` and tests/traffic.rs run under valgrind's DHAT, which counts
//! every byte the step reads and writes in each heap block (the batch's state and scratch, the
//! rod's shared tables).
//!
//!     cargo run --release --example traffic -- LANES STEPS CELLS [houbolt|newmark] [geometric] [vreg=M_PER_S] [law=BIT_LAW]
//!
//! `vreg=` sets the friction's regularisation: tests/traffic.rs widens it so that no node's
//! slope is stiff and the friction correction after the solves, which the count leaves out,
//! never runs.

use auger::low_level::bench::{bench_instances, bench_params};
use auger::low_level::cpu::Batch;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::setup::Tables;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: traffic LANES STEPS CELLS [houbolt|newmark] [geometric] [vreg=M_PER_S] [law=BIT_LAW]";
    let vreg = match args.iter().position(|a| a.starts_with("vreg=")) {
        Some(k) => Some(args.remove(k)["vreg=".len()..].parse::<f64>()?),
        None => None,
    };
    let law = args
        .iter()
        .position(|a| a.starts_with("law="))
        .map(|k| args.remove(k)["law=".len()..].to_string());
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
    if let Some(law) = law {
        p.set("bit_law", &law)?;
    }
    if let Some(v) = vreg {
        p.friction_regularisation_m_s = v;
    }
    let tables = Tables::<f32>::new(&p);
    let mut batch = Batch::new(&tables, bench_instances(&p, lanes));
    batch.run_with(steps, |_| {});
    std::hint::black_box(batch.observables());
    Ok(())
}
