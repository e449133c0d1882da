//! The sweep file (TOML), parsed strictly: unknown keys, wrong types and impossible values are
//! errors naming the field and the value.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// A whole sweep file.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    pub sweep: SweepSection,
    /// Fixed parameter overrides of the preset, by parameter name.
    #[serde(default)]
    pub overrides: BTreeMap<String, toml::Value>,
    /// Randomised parameters: name → distribution.
    #[serde(default)]
    pub random: BTreeMap<String, Distribution>,
    /// Grid axes: name → levels (crossed with each other and with the random draws).
    #[serde(default)]
    pub grid: BTreeMap<String, Vec<toml::Value>>,
    /// None where the file has no `[spacing_study]` (the defaults apply to `sweep`;
    /// `optimize-spacing` refuses). Serialised with the defaults in place of None, so that a
    /// file's fingerprint does not depend on whether it spelt the defaults out.
    #[serde(default, serialize_with = "spacing_or_default")]
    pub spacing_study: Option<SpacingStudy>,
    /// Variance-based sensitivity indices over the `[random.*]` factors (a Saltelli design in
    /// place of independent draws).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<SensitivitySection>,
    /// Run until a stated precision: rounds add rods to every grid point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stopping: Option<StoppingSection>,
    /// `auger optimize-spacing`: the search range and the sequential decisions' settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub optimize: Option<OptimizeSection>,
}

fn spacing_or_default<S: serde::Serializer>(
    study: &Option<SpacingStudy>,
    s: S,
) -> std::result::Result<S::Ok, S::Error> {
    study.clone().unwrap_or_default().serialize(s)
}

/// `[stopping]`: targets on the precision of every grid point's statistics; rounds add rods
/// (`sweep.instances` first, then doubling, or `batch` more each) until every target is met or
/// `max_instances` per grid point is reached.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StoppingSection {
    /// The standard error of each `outputs` mean over the mean, at most this.
    #[serde(default)]
    pub mean_relative_se: Option<f64>,
    /// Half the width of the exceedance probability's Wilson 95 % interval, at most this.
    #[serde(default)]
    pub probability_ci_half_width: Option<f64>,
    /// With `[sensitivity]`: half the width of every S1 and ST interval, at most this.
    #[serde(default)]
    pub index_ci_half_width: Option<f64>,
    /// The outputs `mean_relative_se` applies to (see `sweep::outputs`).
    #[serde(default = "default_stopping_outputs")]
    pub outputs: Vec<String>,
    /// Rods per grid point at most (a Monte Carlo sweep).
    #[serde(default)]
    pub max_instances: i64,
    /// Base samples N at most (a sensitivity sweep; N doubles each round).
    #[serde(default)]
    pub max_base_samples: i64,
    /// Rods added per grid point per round; absent: doubling.
    #[serde(default)]
    pub batch: Option<i64>,
}

fn default_stopping_outputs() -> Vec<String> {
    vec!["max_radius_any_mm".into()]
}

/// `[optimize]`: the widest uniform stabilizer spacing in [min, max] at `resolution_m` whose
/// exceedance probability (`[spacing_study]`'s limit and target) is at most the target.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptimizeSection {
    pub min_spacing_m: f64,
    pub max_spacing_m: f64,
    pub resolution_m: f64,
    /// Of each candidate's decision (Bonferroni-corrected over its looks).
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    /// Rods added to a candidate per look.
    #[serde(default = "default_round")]
    pub round: i64,
    /// Rods at most per candidate.
    #[serde(default = "default_max_rods")]
    pub max_rods: i64,
    /// Candidates scanned past the narrowest one decided above the target.
    #[serde(default = "default_lookahead")]
    pub lookahead: i64,
}

fn default_round() -> i64 {
    32
}
fn default_max_rods() -> i64 {
    512
}
fn default_lookahead() -> i64 {
    2
}

/// `[sensitivity]`: Sobol' indices of named outputs over the sweep's `[random.*]` factors.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensitivitySection {
    #[serde(default = "default_method")]
    pub method: String,
    /// N, a power of two: N·(d + 2) rods per grid point (N·(2d + 2) with second order).
    pub base_samples: i64,
    /// Bootstrap resamples of the base rows for the intervals.
    #[serde(default = "default_bootstrap")]
    pub bootstrap: i64,
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    #[serde(default)]
    pub second_order: bool,
    /// Output names (see `sweep::outputs`).
    pub outputs: Vec<String>,
}

fn default_method() -> String {
    "sobol".into()
}
fn default_bootstrap() -> i64 {
    1000
}
fn default_confidence() -> f64 {
    0.95
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSection {
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Instances per grid point (signed so that a negative count gets this crate's message);
    /// with `[sensitivity]` the design sets it (leave it out or give the same number).
    #[serde(default)]
    pub instances: i64,
    #[serde(default = "default_seed")]
    pub seed: u64,
    #[serde(default)]
    pub design: Design,
    /// Accept instances whose state diverged: they are counted per group, left out of every
    /// statistic and fit, and counted as exceeding in the spacing study. Without it a sweep
    /// with a diverged instance writes no results.json and exits non-zero.
    #[serde(default, skip_serializing_if = "is_false")]
    pub allow_diverged: bool,
    /// Run instances whose time step is above their step limit (experts only).
    #[serde(default, skip_serializing_if = "is_false")]
    pub allow_coarse_dt: bool,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_preset() -> String {
    "paper".into()
}
fn default_seed() -> u64 {
    1
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Design {
    #[default]
    MonteCarlo,
    LatinHypercube,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpacingStudy {
    /// A vibration radius above this anywhere on the rod is an exceedance.
    pub radius_limit_mm: f64,
    /// The recommended spacing is the widest whose estimated exceedance probability is at most this.
    pub target_probability: f64,
    /// The paper's rule: the first point whose mean maximum radius exceeds point 1's by this.
    #[serde(default = "default_jump")]
    pub jump_mm: f64,
}

fn default_jump() -> f64 {
    1.0
}

impl Default for SpacingStudy {
    fn default() -> Self {
        SpacingStudy {
            radius_limit_mm: 40.0,
            target_probability: 0.1,
            jump_mm: 1.0,
        }
    }
}

/// A distribution of one randomised parameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "dist", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Distribution {
    Fixed {
        value: f64,
    },
    Uniform {
        low: f64,
        high: f64,
    },
    Normal {
        mean: f64,
        std: f64,
    },
    TruncatedNormal {
        mean: f64,
        std: f64,
        low: f64,
        high: f64,
    },
    /// ln X ~ N(ln median, sigma²).
    Lognormal {
        median: f64,
        sigma: f64,
    },
    Triangular {
        low: f64,
        mode: f64,
        high: f64,
    },
}

impl Distribution {
    pub fn validate(&self, name: &str) -> Result<()> {
        let bad = |what: &str, v: f64, why: &str| {
            Err(Error::invalid(&format!("random.{name}.{what}"), v, why))
        };
        let finite = |what: &str, v: f64| {
            if v.is_finite() {
                Ok(())
            } else {
                bad(what, v, "must be finite")
            }
        };
        let ordered = |low: f64, high: f64| {
            finite("low", low)?;
            finite("high", high)?;
            if high <= low {
                return bad("high", high, "must exceed low");
            }
            Ok(())
        };
        match *self {
            Distribution::Fixed { value } => finite("value", value),
            Distribution::Uniform { low, high } => ordered(low, high),
            Distribution::Normal { mean, std } => {
                finite("mean", mean)?;
                if !(std.is_finite() && std > 0.0) {
                    return bad("std", std, "must be > 0");
                }
                Ok(())
            }
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                Distribution::Normal { mean, std }.validate(name)?;
                ordered(low, high)?;
                let mass = truncated_mass(mean, std, low, high);
                if mass.is_nan() || mass < MIN_TRUNCATED_MASS {
                    return bad(
                        "low",
                        low,
                        &format!(
                            "with high = {high} the bounds hold {mass:.1e} of the normal's mass (mean {mean}, std {std}), under {MIN_TRUNCATED_MASS:e}: every draw would sit on a bound; move the bounds or the mean"
                        ),
                    );
                }
                Ok(())
            }
            Distribution::Lognormal { median, sigma } => {
                if !(median.is_finite() && median > 0.0) {
                    return bad("median", median, "must be > 0");
                }
                if !(sigma.is_finite() && sigma > 0.0) {
                    return bad("sigma", sigma, "must be > 0");
                }
                Ok(())
            }
            Distribution::Triangular { low, mode, high } => {
                finite("low", low)?;
                finite("mode", mode)?;
                finite("high", high)?;
                if !(low <= mode && mode <= high && low < high) {
                    return bad("mode", mode, "needs low <= mode <= high and low < high");
                }
                Ok(())
            }
        }
    }

    /// The value at cumulative probability u ∈ (0, 1) (inverse CDF).
    pub fn quantile(&self, u: f64) -> f64 {
        use statrs::distribution::{ContinuousCDF, Normal};
        let std_normal = Normal::new(0.0, 1.0).expect("standard normal");
        match *self {
            Distribution::Fixed { value } => value,
            Distribution::Uniform { low, high } => low + u * (high - low),
            Distribution::Normal { mean, std } => mean + std * std_normal.inverse_cdf(u),
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => {
                let a = std_normal.cdf((low - mean) / std);
                let b = std_normal.cdf((high - mean) / std);
                (mean + std * std_normal.inverse_cdf(a + u * (b - a))).clamp(low, high)
            }
            Distribution::Lognormal { median, sigma } => {
                median * (sigma * std_normal.inverse_cdf(u)).exp()
            }
            Distribution::Triangular { low, mode, high } => {
                let c = (mode - low) / (high - low);
                if u < c {
                    low + (u * (high - low) * (mode - low)).sqrt()
                } else {
                    high - ((1.0 - u) * (high - low) * (high - mode)).sqrt()
                }
            }
        }
    }
}

/// The least share of a normal's mass a truncated normal's bounds may hold: below it the
/// inverse CDF has no digits left between the bounds.
pub const MIN_TRUNCATED_MASS: f64 = 1e-6;

/// P(low < X < high) for X ~ N(mean, std²), from the tail nearer the bounds so that far tails
/// keep their digits.
fn truncated_mass(mean: f64, std: f64, low: f64, high: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let n = Normal::new(0.0, 1.0).expect("standard normal");
    let (a, b) = ((low - mean) / std, (high - mean) / std);
    if a > 0.0 {
        n.sf(a) - n.sf(b)
    } else {
        n.cdf(b) - n.cdf(a)
    }
}

impl std::fmt::Display for Distribution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Distribution::Fixed { value } => write!(f, "fixed({value})"),
            Distribution::Uniform { low, high } => write!(f, "uniform({low}, {high})"),
            Distribution::Normal { mean, std } => write!(f, "normal(mean {mean}, std {std})"),
            Distribution::TruncatedNormal {
                mean,
                std,
                low,
                high,
            } => write!(
                f,
                "truncated-normal(mean {mean}, std {std}, low {low}, high {high})"
            ),
            Distribution::Lognormal { median, sigma } => {
                write!(f, "lognormal(median {median}, sigma {sigma})")
            }
            Distribution::Triangular { low, mode, high } => {
                write!(f, "triangular({low}, {mode}, {high})")
            }
        }
    }
}

/// Parses a sweep file's text; `origin` names it in errors: a syntax error by line and column,
/// a wrong value by its key path (`sweep.instances`) as well.
pub fn parse(text: &str, origin: &str) -> Result<SweepFile> {
    let de = toml::Deserializer::parse(text)
        .map_err(|e| Error::file(origin, crate::error::located(text, &e)))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let what = crate::error::located(text, e.inner());
        match path.as_str() {
            "" | "." => Error::file(origin, what),
            _ => Error::file(origin, format!("{path}: {what}")),
        }
    })
}
