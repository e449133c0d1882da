//! A 1000-instance sweep on the CPU backend (all cores): the smoke sweep's four groups × 250
//! rods, 0.5 s of drilling each. Throughput in instance-steps per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};

use auger::backend::Engine;
use auger::sweep::plan::SweepPlan;
use auger::sweep::run::run_range;
use auger::sweep::schema::parse;

fn sweep_1000(c: &mut Criterion) {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/smoke.toml")).unwrap();
    let mut file = parse(&text, "smoke.toml").unwrap();
    file.sweep.instances = 250;
    file.overrides
        .insert("duration_s".into(), toml::Value::Float(0.5));
    file.overrides
        .insert("settle_s".into(), toml::Value::Float(0.2));
    let plan = SweepPlan::new(file).unwrap();
    let total = plan.total_instances();
    let mut group = c.benchmark_group("sweep");
    group.throughput(Throughput::Elements(
        total as u64 * plan.base.steps() as u64,
    ));
    group.sample_size(10);
    group.bench_function("1000_instances_cpu", |b| {
        b.iter(|| {
            run_range(
                &plan,
                0..total,
                &Engine::cpu(0),
                &auger::progress::Stage::quiet(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, sweep_1000);
criterion_main!(benches);
