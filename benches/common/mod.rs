//! What every benchmark here shares: few samples of a few seconds, so `cargo bench` stays short
//! on a 2-core machine while each estimate keeps a confidence interval.

use criterion::Criterion;

pub fn quick(seconds: u64) -> Criterion {
    Criterion::default()
        .sample_size(10)
        .measurement_time(std::time::Duration::from_secs(seconds))
}
