//! Exact summaries of samples too large to hold in memory, fed value by value over repeated
//! passes over the instance table: the sum, then the squared deviations from the mean, then the
//! order statistics `summary_from` reads, each found by a radix selection on the values' total
//! order, 8 bits per pass. The result is `stats::summarise`'s, bit for bit, in memory bounded
//! by the number of samples (256 counters per order statistic sought), not by their sizes.

use crate::analysis::stats::{ranks_read, summary_from, Summary};

/// Passes of the selection: 8 bits of the 64-bit key each.
const DIGIT_BITS: u32 = 8;
const SELECT_PASSES: u32 = 64 / DIGIT_BITS;

/// The IEEE total order as an unsigned key (`f64::total_cmp`'s order).
fn key(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

fn value(key: u64) -> f64 {
    f64::from_bits(if key >> 63 == 1 {
        key & !(1 << 63)
    } else {
        !key
    })
}

/// One order statistic being narrowed: the key's top bits found so far, and its rank among
/// the values that share them.
#[derive(Clone, Debug)]
struct Target {
    rank: usize,
    remaining: u64,
    prefix: u64,
}

#[derive(Clone, Debug, Default)]
struct Sample {
    n: usize,
    sum: f64,
    mean: f64,
    deviations: f64,
    targets: Vec<Target>,
    /// This pass's distinct prefixes (their known top bits, shifted down), sorted, each with
    /// its digit histogram.
    prefixes: Vec<u64>,
    histograms: Vec<[u64; 1 << DIGIT_BITS]>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Pass {
    Sum,
    Deviations,
    Select(u32),
    Done,
}

/// Summaries of `count` samples, fed over passes.
#[derive(Clone, Debug)]
pub struct Summaries {
    samples: Vec<Sample>,
    pass: Pass,
}

impl Summaries {
    pub fn new(count: usize) -> Self {
        // The sums start from −0.0, as `Iterator::sum`'s.
        let sample = Sample {
            sum: -0.0,
            ..Default::default()
        };
        Summaries {
            samples: vec![sample; count],
            pass: Pass::Sum,
        }
    }

    /// Whether another pass over the values is needed.
    pub fn needs_pass(&self) -> bool {
        self.pass != Pass::Done
    }

    /// One value of sample `s`, in its order (the same order every pass).
    #[inline]
    pub fn feed(&mut self, s: usize, v: f64) {
        let sample = &mut self.samples[s];
        match self.pass {
            Pass::Sum => {
                sample.n += 1;
                sample.sum += v;
            }
            Pass::Deviations => sample.deviations += (v - sample.mean).powi(2),
            Pass::Select(p) => {
                if sample.prefixes.is_empty() {
                    return;
                }
                let k = key(v);
                let shift = 64 - DIGIT_BITS * (p + 1);
                let known = k.checked_shr(shift + DIGIT_BITS).unwrap_or(0);
                if let Ok(i) = sample.prefixes.binary_search(&known) {
                    sample.histograms[i][((k >> shift) & 0xff) as usize] += 1;
                }
            }
            Pass::Done => {}
        }
    }

    /// Ends a pass: what it gathered sets up the next.
    pub fn end_pass(&mut self) {
        self.pass = match self.pass {
            Pass::Sum => {
                for s in &mut self.samples {
                    s.mean = s.sum / s.n as f64;
                }
                Pass::Deviations
            }
            Pass::Deviations => {
                for s in &mut self.samples {
                    if s.n <= 1 {
                        s.deviations = 0.0;
                    }
                    s.targets = ranks_read(s.n)
                        .into_iter()
                        .map(|rank| Target {
                            rank,
                            remaining: rank as u64,
                            prefix: 0,
                        })
                        .collect();
                    s.set_prefixes(0);
                }
                Pass::Select(0)
            }
            Pass::Select(p) => {
                let shift = 64 - DIGIT_BITS * (p + 1);
                for s in &mut self.samples {
                    for t in &mut s.targets {
                        let known = t.prefix.checked_shr(shift + DIGIT_BITS).unwrap_or(0);
                        let i = s
                            .prefixes
                            .binary_search(&known)
                            .expect("a target's prefix is counted");
                        let mut below = 0;
                        for (digit, &count) in s.histograms[i].iter().enumerate() {
                            if below + count > t.remaining {
                                t.prefix |= (digit as u64) << shift;
                                t.remaining -= below;
                                break;
                            }
                            below += count;
                        }
                    }
                    s.set_prefixes(p + 1);
                }
                if p + 1 == SELECT_PASSES {
                    Pass::Done
                } else {
                    Pass::Select(p + 1)
                }
            }
            Pass::Done => Pass::Done,
        };
        // A pass with nothing to select is skipped.
        if matches!(self.pass, Pass::Select(_)) && self.samples.iter().all(|s| s.targets.is_empty())
        {
            self.pass = Pass::Done;
        }
    }

    /// The summaries, once no pass is needed.
    pub fn finish(self) -> Vec<Summary> {
        assert!(
            !self.needs_pass(),
            "summaries finished before their last pass"
        );
        self.samples
            .into_iter()
            .map(|s| {
                let at = |i: usize| {
                    let t = s.targets.iter().find(|t| t.rank == i).expect("a rank read");
                    value(t.prefix)
                };
                summary_from(s.n, s.mean, s.deviations, &at)
            })
            .collect()
    }
}

impl Sample {
    /// The distinct known prefixes before select pass `p`, with zeroed histograms.
    fn set_prefixes(&mut self, p: u32) {
        let known_bits = DIGIT_BITS * p;
        let mut prefixes: Vec<u64> = self
            .targets
            .iter()
            .map(|t| t.prefix.checked_shr(64 - known_bits).unwrap_or(0))
            .collect();
        prefixes.sort_unstable();
        prefixes.dedup();
        if p == SELECT_PASSES {
            prefixes.clear();
        }
        self.histograms = vec![[0; 1 << DIGIT_BITS]; prefixes.len()];
        self.prefixes = prefixes;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::stats::summarise;
    use crate::rng::{block, unit_f64};

    /// Feeds one in-memory sample through every pass.
    fn summarise_passes(values: &[f64]) -> Summary {
        let mut s = Summaries::new(1);
        while s.needs_pass() {
            for &v in values {
                s.feed(0, v);
            }
            s.end_pass();
        }
        s.finish().remove(0)
    }

    fn same(a: &Summary, b: &Summary) {
        let bits = |s: &Summary| {
            [
                s.mean, s.std, s.p5, s.p50, s.p95, s.mean_se, s.p5_se, s.p50_se, s.p95_se,
            ]
            // Every NaN is one value here: results.json writes it as null.
            .map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() })
        };
        assert_eq!(bits(a), bits(b), "{a:?} vs {b:?}");
    }

    #[test]
    fn keys_keep_the_total_order() {
        let v = [
            f64::NEG_INFINITY,
            -2.5,
            -0.0,
            0.0,
            1e-300,
            3.0,
            f64::INFINITY,
        ];
        for w in v.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{w:?}");
        }
        for x in v {
            assert_eq!(value(key(x)).to_bits(), x.to_bits());
        }
    }

    #[test]
    fn streamed_summaries_are_the_sorted_ones_bit_for_bit() {
        let mut counter = 0;
        let mut uniform = || {
            counter += 1;
            unit_f64(block(7, 0, 0, counter))
        };
        for n in [0usize, 1, 2, 3, 10, 101, 4099] {
            // Continuous values, heavy ties (a contact fraction's zeros) and signed zeros.
            let smooth: Vec<f64> = (0..n).map(|_| uniform() * 40.0 - 5.0).collect();
            let tied: Vec<f64> = (0..n).map(|_| (uniform() * 3.0).floor()).collect();
            let zeros: Vec<f64> = (0..n)
                .map(|i| if i % 2 == 0 { -0.0 } else { 0.0 })
                .collect();
            for v in [&smooth, &tied, &zeros] {
                same(&summarise_passes(v), &summarise(v));
            }
        }
    }

    #[test]
    fn several_samples_interleaved_are_each_their_own() {
        let a: Vec<f64> = (0..500).map(|i| ((i * 37) % 101) as f64).collect();
        let b: Vec<f64> = (0..70).map(|i| -(i as f64).sqrt()).collect();
        let mut s = Summaries::new(3);
        while s.needs_pass() {
            for (i, &x) in a.iter().enumerate() {
                s.feed(0, x);
                if let Some(&y) = b.get(i) {
                    s.feed(2, y);
                }
            }
            s.end_pass();
        }
        let out = s.finish();
        same(&out[0], &summarise(&a));
        same(&out[2], &summarise(&b));
        same(&out[1], &summarise(&[]));
    }
}
