//! Both backends on the same instances: instance-steps per second of the 40-cell paper rod, the
//! CPU on every core and the GPU on the adapter wgpu finds (skipped, with the reason, if none).

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

use auger::backend::{BackendChoice, Engine};
use auger::low_level::bench::{bench_instances, bench_params};
use auger::low_level::setup::Tables;

fn backends(c: &mut Criterion) {
    let steps = 50;
    let p = bench_params(40, steps).expect("valid bench rod");
    let tables = Tables::<f32>::new(&p);
    let mut engines = vec![Engine::cpu(0)];
    match Engine::select(BackendChoice::Gpu, 0, &auger::progress::Quiet) {
        Ok(g) => {
            eprintln!("gpu: {}", g.device());
            engines.push(g);
        }
        Err(e) => eprintln!("skipping the gpu rows: {e}"),
    }
    let mut group = c.benchmark_group("backends");
    for instances in [1024u32, 4096] {
        let params = bench_instances(&p, instances);
        group.throughput(Throughput::Elements(instances as u64 * steps as u64));
        for e in &engines {
            group.bench_with_input(
                BenchmarkId::new(e.kind(), instances),
                &params,
                |b, params| {
                    b.iter(|| {
                        e.run(&tables, params, &auger::progress::Stage::quiet())
                            .expect("run")
                    })
                },
            );
        }
    }
    group.finish();
}

criterion_group!(name = benches; config = common::quick(5); targets = backends);
criterion_main!(benches);
