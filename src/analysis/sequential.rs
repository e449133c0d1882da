//! Sequential decisions on an exceedance probability, and the search for the widest stabilizer
//! spacing whose probability is at most a target.
//!
//! A decision adds rods to one candidate in rounds until the Wilson interval of its exceedance
//! probability lies wholly below the target ("below"), wholly above it ("above"), or the cap is
//! reached ("undecided"). The interval is taken at level 1 − α/L, where α = 1 − confidence and L
//! the number of looks the cap allows (Bonferroni over the looks): repeated looks at one
//! interval would otherwise decide wrongly more often than α, and with this level the chance
//! that any look at a candidate decides wrongly is at most α (union bound).
//!
//! The search assumes, as the physics roughly gives, that the exceedance grows with the
//! spacing, but not strictly (a rod can vibrate more at 12 m than at 16 m): it bisects the
//! candidates, then scans a few candidates wider than the narrowest "above" and continues from
//! any that is "below". An undecided candidate is not recommended (it was not shown below).

use serde::Serialize;
use statrs::distribution::{ContinuousCDF, Normal};

use crate::error::{Error, Result};

/// The outcome of one candidate's decision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Decision {
    Below,
    Above,
    Undecided,
}

/// How decisions are made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sequential {
    pub target: f64,
    pub confidence: f64,
    /// Rods added per look.
    pub round: u32,
    /// Rods at most per candidate.
    pub max_rods: u32,
}

/// One candidate's decision and the rods behind it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Trial {
    pub spacing_m: f64,
    pub rods: u32,
    pub exceeding: u32,
    pub probability: f64,
    /// The Wilson interval at the corrected level the decision used.
    pub ci: [f64; 2],
    pub decision: Decision,
}

/// The Wilson score interval of k in n at two-sided level `level`.
pub fn wilson(k: u32, n: u32, level: f64) -> [f64; 2] {
    let z = Normal::new(0.0, 1.0)
        .expect("standard normal")
        .inverse_cdf(0.5 + level / 2.0);
    crate::analysis::stats::wilson_z(k as u64, n as u64, z)
}

impl Sequential {
    /// Checks the settings; `field` prefixes the names in errors.
    pub fn validate(&self, field: &str) -> Result<()> {
        if !(self.target > 0.0 && self.target < 1.0) {
            return Err(Error::invalid(
                &format!("{field}.target_probability"),
                self.target,
                "must be in (0, 1)",
            ));
        }
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(Error::invalid(
                &format!("{field}.confidence"),
                self.confidence,
                "must be in (0, 1)",
            ));
        }
        if self.round == 0 {
            return Err(Error::invalid(
                &format!("{field}.round"),
                self.round,
                "must be at least 1",
            ));
        }
        if self.max_rods < self.round {
            return Err(Error::invalid(
                &format!("{field}.max_rods"),
                self.max_rods,
                &format!("must be at least one round ({} rods)", self.round),
            ));
        }
        Ok(())
    }

    /// The looks the cap allows.
    pub fn looks(&self) -> u32 {
        self.max_rods.div_ceil(self.round)
    }

    /// The level of each look's interval: 1 − α/L.
    pub fn look_level(&self) -> f64 {
        1.0 - (1.0 - self.confidence) / self.looks() as f64
    }

    /// Decides the candidate at `spacing_m`; `exceeding(from, to)` runs rods `from..to` there
    /// and returns how many exceeded.
    pub fn decide(
        &self,
        spacing_m: f64,
        exceeding: &mut dyn FnMut(u32, u32) -> Result<u32>,
    ) -> Result<Trial> {
        let level = self.look_level();
        let (mut n, mut k) = (0u32, 0u32);
        loop {
            let to = (n + self.round).min(self.max_rods);
            k += exceeding(n, to)?;
            n = to;
            let ci = wilson(k, n, level);
            let decision = if ci[1] <= self.target {
                Some(Decision::Below)
            } else if ci[0] > self.target {
                Some(Decision::Above)
            } else if n >= self.max_rods {
                Some(Decision::Undecided)
            } else {
                None
            };
            if let Some(decision) = decision {
                return Ok(Trial {
                    spacing_m,
                    rods: n,
                    exceeding: k,
                    probability: k as f64 / n as f64,
                    ci,
                    decision,
                });
            }
        }
    }
}

/// The search's outcome: every candidate tried, in the order tried, and the recommendation.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    pub trials: Vec<Trial>,
    /// Index into the candidates of the widest spacing decided "below"; None where even the
    /// narrowest was not.
    pub recommended: Option<usize>,
}

/// The widest of `candidates` (ascending) decided "below", by bisection and a scan of
/// `lookahead` candidates past the narrowest "above" (see the module's notes).
pub fn search(
    candidates: &[f64],
    lookahead: usize,
    decide: &mut dyn FnMut(f64) -> Result<Trial>,
) -> Result<Search> {
    let n = candidates.len();
    let mut tried: Vec<Option<Trial>> = vec![None; n];
    let mut order = vec![];
    let mut below = |i: usize, tried: &mut Vec<Option<Trial>>| -> Result<bool> {
        if tried[i].is_none() {
            tried[i] = Some(decide(candidates[i])?);
            order.push(i);
        }
        Ok(tried[i]
            .as_ref()
            .is_some_and(|t| t.decision == Decision::Below))
    };
    let recommended = if n == 0 {
        None
    } else if below(n - 1, &mut tried)? {
        Some(n - 1)
    } else if !below(0, &mut tried)? {
        None
    } else {
        // Invariant: lo is below, hi is not.
        let (mut lo, mut hi) = (0, n - 1);
        loop {
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if below(mid, &mut tried)? {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let mut wider_below = None;
            for j in hi + 1..(hi + 1 + lookahead).min(n) {
                if below(j, &mut tried)? {
                    wider_below = Some(j);
                }
            }
            match wider_below {
                // The widest spacing is known not to be below: bisect again above it.
                Some(j) => {
                    lo = j;
                    hi = n - 1;
                    if hi - lo <= 1 {
                        break Some(lo);
                    }
                }
                None => break Some(lo),
            }
        }
    };
    let trials = order
        .into_iter()
        .map(|i| tried[i].clone().expect("tried"))
        .collect();
    Ok(Search {
        trials,
        recommended,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_at_95_percent_is_the_published_interval() {
        let [lo, hi] = wilson(1, 10, 0.95);
        assert!((lo - 0.0179).abs() < 1e-4 && (hi - 0.4042).abs() < 1e-4);
    }

    #[test]
    fn a_clear_candidate_is_decided_in_one_round_and_a_close_one_at_the_cap() {
        let seq = Sequential {
            target: 0.1,
            confidence: 0.95,
            round: 50,
            max_rods: 400,
        };
        // 8 looks: each at 1 − 0.05/8, z = 2.50; 0 of n is below 0.1 once z²/(n + z²) ≤ 0.1,
        // i.e. n ≥ 9z² = 56: the second round.
        let none = seq.decide(4.0, &mut |_, _| Ok(0)).unwrap();
        assert_eq!((none.decision, none.rods), (Decision::Below, 100));
        let all = seq.decide(4.0, &mut |a, b| Ok(b - a)).unwrap();
        assert_eq!((all.decision, all.rods), (Decision::Above, 50));
        // Exactly at the target: never decided.
        let close = seq.decide(4.0, &mut |a, b| Ok((b - a) / 10)).unwrap();
        assert_eq!((close.decision, close.rods), (Decision::Undecided, 400));
    }

    #[test]
    fn the_search_finds_a_wider_below_past_a_local_bump() {
        // Candidates 0..=10; "below" at 0–3 and again at 6 (a bump at 4–5), above beyond.
        let candidates: Vec<f64> = (0..=10).map(|i| i as f64).collect();
        let mut decide = |s: f64| -> Result<Trial> {
            let below = s <= 3.0 || s == 6.0;
            Ok(Trial {
                spacing_m: s,
                rods: 1,
                exceeding: 0,
                probability: 0.0,
                ci: [0.0, 0.0],
                decision: if below {
                    Decision::Below
                } else {
                    Decision::Above
                },
            })
        };
        let without = search(&candidates, 0, &mut decide).unwrap();
        let with = search(&candidates, 3, &mut decide).unwrap();
        assert_eq!(without.recommended, Some(3));
        assert_eq!(with.recommended, Some(6));
        assert!(with.trials.len() < candidates.len(), "not a full scan");
    }
}
