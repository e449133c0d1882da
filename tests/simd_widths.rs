//! The step compiled for each vector unit gives the same bits (simd.rs): Rust contracts no
//! multiply–add into an FMA, so AVX2 and AVX-512 copies of the hot loops must agree with the
//! baseline to the last bit, full blocks, quarter blocks and a tail lane alike. One test in its own binary,
//! since the width limit is process-wide.

use auger::backend::cpu::Batch;
use auger::bench::{bench_instances, bench_params};
use auger::integrate::scheme::Integrator;
use auger::setup::Tables;
use auger::simd::{chosen_width, limit_width, Width};

fn run(integrator: Integrator) -> Vec<u64> {
    let mut p = bench_params(20, 400).unwrap();
    p.integrator = integrator;
    let tables = Tables::<f32>::new(&p);
    // Two full blocks, a quarter block and a tail lane.
    let mut batch = Batch::new(&tables, bench_instances(&p, 37));
    batch.run_with(tables.steps, |_| {});
    let obs = batch.observables();
    let json = serde_json::to_value(&obs).unwrap();
    let mut bits = vec![];
    collect(&json, &mut bits);
    bits
}

fn collect(v: &serde_json::Value, out: &mut Vec<u64>) {
    match v {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap().to_bits()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| collect(x, out)),
        serde_json::Value::Object(o) => o.values().for_each(|x| collect(x, out)),
        _ => {}
    }
}

#[test]
fn every_vector_width_gives_the_same_bits() {
    for integrator in [Integrator::Houbolt, Integrator::Newmark] {
        let mut seen = vec![];
        for w in [Width::Avx512, Width::Avx2, Width::Baseline] {
            limit_width(w);
            let got = chosen_width();
            if seen.iter().any(|(g, _)| *g == got) {
                continue;
            }
            seen.push((got, run(integrator)));
        }
        limit_width(Width::Avx512);
        println!(
            "{integrator:?}: widths this CPU has: {:?}",
            seen.iter().map(|s| s.0).collect::<Vec<_>>()
        );
        assert!(seen.iter().any(|s| s.0 == Width::Baseline));
        let (_, base) = seen.iter().find(|s| s.0 == Width::Baseline).unwrap();
        assert!(base.len() > 100, "observables to compare");
        for (w, bits) in &seen {
            assert_eq!(bits, base, "{w:?} differs from the baseline");
        }
    }
}
