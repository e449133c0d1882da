//! The sensitivity analysis's own cost (not the rods'): the Saltelli design's points and the
//! estimators with B = 1000 bootstrap resamples, at N = 4096 base rows and d = 8 factors.

mod common;

use criterion::{criterion_group, criterion_main, Criterion};

use auger::analysis::sobol::{analyse, Bootstrap, Design};

fn sobol(c: &mut Criterion) {
    let design = Design {
        base_rows: 4096,
        factors: 8,
        second_order: false,
        seed: 3,
    };
    let mut group = c.benchmark_group("sobol");
    group.bench_function("design points, N = 4096, d = 8", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for run in 0..design.runs() {
                for f in 0..design.factors {
                    sum += design.unit(run, f);
                }
            }
            sum
        })
    });
    // A smooth output of all eight factors, so no index is trivially zero.
    let y: Vec<f64> = (0..design.runs())
        .map(|run| {
            (0..design.factors)
                .map(|f| (f as f64 + 1.0) * design.unit(run, f).sin())
                .sum::<f64>()
        })
        .collect();
    let boot = Bootstrap {
        resamples: 1000,
        confidence: 0.95,
        seed: 1,
    };
    group.bench_function("indices + 1000 bootstrap resamples, N = 4096, d = 8", |b| {
        b.iter(|| analyse(&y, design.factors, false, boot).unwrap())
    });
    group.finish();
}

criterion_group!(name = benches; config = common::quick(5); targets = sobol);
criterion_main!(benches);
