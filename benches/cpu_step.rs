//! Throughput of the CPU step: instance-steps per second for one lane-major batch on one core.

mod common;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};

use auger::low_level::cpu::Batch;
use auger::low_level::setup::Tables;
use auger::model::instance::InstanceParams;
use auger::Params;

fn cpu_step(c: &mut Criterion) {
    let p = Params::paper();
    let tables = Tables::<f32>::new(&p);
    let steps = 200u32;
    let mut group = c.benchmark_group("cpu_step");
    for lanes in [1usize, 8, 32] {
        let params: Vec<InstanceParams> = (0..lanes)
            .map(|i| InstanceParams::new(&p, 1, i as u32))
            .collect();
        group.throughput(Throughput::Elements(lanes as u64 * steps as u64));
        group.bench_with_input(BenchmarkId::new("lanes", lanes), &lanes, |b, _| {
            let mut batch = Batch::new(&tables, params.clone());
            b.iter(|| {
                for _ in 0..steps {
                    batch.step();
                }
            })
        });
    }
    group.finish();
}

criterion_group!(name = benches; config = common::quick(3); targets = cpu_step);
criterion_main!(benches);
