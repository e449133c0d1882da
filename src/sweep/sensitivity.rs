//! A sweep's `[sensitivity]` section made ready: the Saltelli design over the `[random.*]`
//! factors (per grid point), the outputs analysed and the bootstrap's settings.
//!
//! The pick-load perturbation's realisation is a random input too, though no distribution
//! names it: where the rods have perturbations it is one more factor, `pick_load_noise`, whose
//! "value" in a run is the perturbation stream of its base row's A or B matrix. So the
//! perturbation's share of the variance is an index like any other, instead of noise that
//! inflates every factor's total index.

use crate::analysis::sobol::{Design, MAX_BASE_ROWS, MAX_FACTORS};
use crate::error::{Error, Result};
use crate::sweep::outputs::{self, Output};
use crate::sweep::schema::SensitivitySection;

/// The factor that stands for the pick-load perturbation's realisation.
pub const NOISE_FACTOR: &str = "pick_load_noise";

/// The smallest base sample: fewer rows leave the bootstrap nothing to resample.
pub const MIN_BASE_ROWS: u32 = 16;

#[derive(Clone, Debug)]
pub struct Sensitivity {
    pub design: Design,
    /// The `[random.*]` names in the plan's order, then `pick_load_noise` where present.
    pub factors: Vec<String>,
    /// Whether the last factor is the perturbation's realisation.
    pub noise_factor: bool,
    pub outputs: Vec<Output>,
    pub bootstrap: u32,
    pub confidence: f64,
}

impl Sensitivity {
    /// Checks the section against the sweep's factors; `perturbed` says whether any rod has
    /// pick-load perturbations (then their realisation is a factor).
    pub fn new(
        s: &SensitivitySection,
        random: &[String],
        perturbed: bool,
        points: usize,
        seed: u64,
    ) -> Result<Self> {
        if s.method != "sobol" {
            return Err(Error::invalid(
                "sensitivity.method",
                &s.method,
                "the method is \"sobol\"",
            ));
        }
        let n = s.base_samples;
        if !(n >= MIN_BASE_ROWS as i64 && n <= MAX_BASE_ROWS as i64 && (n & (n - 1)) == 0) {
            return Err(Error::invalid(
                "sensitivity.base_samples",
                n,
                &format!(
                    "must be a power of two from {MIN_BASE_ROWS} to {MAX_BASE_ROWS} (the Sobol' sequence's balance)"
                ),
            ));
        }
        if !(20..=100_000).contains(&s.bootstrap) {
            return Err(Error::invalid(
                "sensitivity.bootstrap",
                s.bootstrap,
                "must be from 20 to 100000 resamples",
            ));
        }
        if !(s.confidence > 0.0 && s.confidence < 1.0) {
            return Err(Error::invalid(
                "sensitivity.confidence",
                s.confidence,
                "must be in (0, 1)",
            ));
        }
        if random.is_empty() {
            return Err(Error::invalid(
                "sensitivity",
                "no [random.*] factors",
                "the factors are the sweep's [random.*] parameters: name at least one",
            ));
        }
        let mut factors = random.to_vec();
        if perturbed {
            factors.push(NOISE_FACTOR.into());
        }
        if factors.len() > MAX_FACTORS {
            return Err(Error::invalid(
                "random",
                format!("{} factors", factors.len()),
                &format!("a Sobol' design takes at most {MAX_FACTORS}"),
            ));
        }
        let outputs = outputs::parse("sensitivity.outputs", &s.outputs, points)?;
        Ok(Sensitivity {
            design: Design {
                base_rows: n as u32,
                factors: factors.len(),
                second_order: s.second_order,
                seed: (seed ^ (seed >> 32)) as u32,
            },
            factors,
            noise_factor: perturbed,
            outputs,
            bootstrap: s.bootstrap as u32,
            confidence: s.confidence,
        })
    }

    /// Runs per grid point: N·(d + 2), or N·(2d + 2) with second order.
    pub fn runs(&self) -> u32 {
        self.design.runs()
    }

    /// The perturbation stream of run `run` within its grid point (whose seed the plan sets):
    /// its base row's A or B stream, as the design gives the noise factor (each run its own
    /// without that factor). It does not depend on N, so doubling N keeps the earlier rows' rods.
    pub fn noise_stream(&self, run: u32) -> u32 {
        if !self.noise_factor {
            return run;
        }
        let (row, _) = self.design.row_and_column(run);
        let from_b = self.design.from_b(run, self.design.factors - 1);
        row * 2 + from_b as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> SensitivitySection {
        SensitivitySection {
            method: "sobol".into(),
            base_samples: 32,
            bootstrap: 100,
            confidence: 0.95,
            second_order: false,
            outputs: vec!["impacts".into()],
        }
    }

    #[test]
    fn more_factors_than_the_sequence_has_dimensions_are_refused() {
        let names: Vec<String> = (0..MAX_FACTORS).map(|i| format!("f{i}")).collect();
        assert!(Sensitivity::new(&section(), &names, false, 5, 1).is_ok());
        let e = Sensitivity::new(&section(), &names, true, 5, 1).unwrap_err();
        assert!(e.to_string().contains("at most 128"), "{e}");
    }

    #[test]
    fn the_noise_factor_follows_the_matrix_its_column_takes() {
        let s = Sensitivity::new(&section(), &["a".into()], true, 5, 1).unwrap();
        // d = 2 (a, noise): rows of A, AB_a, AB_noise, B.
        let streams: Vec<u32> = (0..4).map(|run| s.noise_stream(run)).collect();
        assert_eq!(
            streams,
            [0, 0, 1, 1],
            "A and AB_a share A's stream; AB_noise and B take B's"
        );
        assert_eq!(
            s.noise_stream(4),
            2,
            "the next base row has its own streams"
        );
    }
}
