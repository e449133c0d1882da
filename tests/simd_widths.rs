//! The step compiled for each vector unit gives the same bits (simd.rs): Rust contracts no
//! multiply–add into an FMA, so AVX2 and AVX-512 copies of the hot loops must agree with the
//! baseline to the last bit, wide, full and quarter blocks and a tail lane alike. Its own binary
//! without the test harness, since the width limit is process-wide (the trials run one at a
//! time) and a width this CPU lacks is reported as ignored, not passed.

use auger::low_level::bench::{bench_instances, bench_params};
use auger::low_level::cpu::Batch;
use auger::low_level::integrate::scheme::Integrator;
use auger::low_level::setup::Tables;
use auger::low_level::simd::{chosen_width, limit_width, Width};

fn run(integrator: Integrator) -> Vec<u64> {
    let mut p = bench_params(20, 400).unwrap();
    p.integrator = integrator;
    let tables = Tables::<f32>::new(&p);
    // A wide block (AVX-512's 64 lanes), a full block, a quarter block and a tail lane.
    let mut batch = Batch::new(&tables, bench_instances(&p, 85));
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

/// Whether this CPU runs `w` (the dispatch picks it when allowed).
fn available(w: Width) -> bool {
    limit_width(w);
    let got = chosen_width();
    limit_width(Width::Avx512);
    got == w
}

/// Width `w` gives the baseline's bits with both integrators.
fn same_bits_as_the_baseline(w: Width) -> Result<(), libtest_mimic::Failed> {
    for integrator in [Integrator::Houbolt, Integrator::Newmark] {
        limit_width(Width::Baseline);
        let base = run(integrator);
        limit_width(w);
        let got = (chosen_width(), run(integrator));
        limit_width(Width::Avx512);
        if got.0 != w {
            return Err(format!("{w:?} was not chosen ({:?} was)", got.0).into());
        }
        if base.len() <= 100 {
            return Err("too few observables to compare".into());
        }
        if got.1 != base {
            return Err(format!("{integrator:?}: {w:?} differs from the baseline").into());
        }
    }
    Ok(())
}

fn main() {
    use libtest_mimic::{Arguments, Trial};
    let mut args = Arguments::from_args();
    args.test_threads = Some(1);
    let trials = [
        ("avx512_gives_the_baseline_bits", Width::Avx512),
        ("avx2_gives_the_baseline_bits", Width::Avx2),
    ]
    .into_iter()
    .map(|(name, w)| {
        let missing = !available(w);
        if missing {
            eprintln!("{name}: ignored, this CPU has no {w:?}");
        }
        Trial::test(name, move || same_bits_as_the_baseline(w)).with_ignored_flag(missing)
    })
    .collect();
    libtest_mimic::run(&args, trials).exit();
}
