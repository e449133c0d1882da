//! A drill-ahead study's settings, checked before anything runs: the seam, the coal's hardness
//! field, the steering law, the sections, and the memory and rods the study will take.

use super::steering::SteeringLaw;
use super::*;
use crate::error::{Error, Result};
use crate::rng;
use crate::Params;
use serde::Serialize;

/// The rod parameters a drill-ahead study sets itself, per hole and per section: a `--set` of
/// one would be overridden, so it is refused (`--duration` sets the run length).
pub const STUDY_PARAMETERS: &[&str] = &[
    "length_m",
    "cells",
    "measure_points_m",
    "stabilizer_spacing_m",
    "stabilizer_positions_m",
    "incline_deg",
    "hardness_f",
    "duration_s",
    "settle_s",
    "specific_energy_ratio",
    // Each section's rod fills the hole drilled so far: no span stands outside it.
    "hole_depth_m",
];

/// Which way the holes run in the seam.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HoleCourse {
    /// Level, along the seam's strike: the dip tilts the seam across the hole, and the rod's
    /// weight has no part along its axis.
    #[default]
    Strike,
    /// Up the seam's dip (docs/MODEL.md's reading: the hole rises at the seam's incline): the seam's
    /// plane holds the hole's sideways direction, so only the vertical-plane deviation leaves
    /// it, and the feed also lifts the rod's weight along the incline.
    UpDip,
}

impl std::fmt::Display for HoleCourse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            HoleCourse::Strike => "strike",
            HoleCourse::UpDip => "up-dip",
        })
    }
}

impl std::str::FromStr for HoleCourse {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, String> {
        match text {
            "strike" => Ok(HoleCourse::Strike),
            "up-dip" => Ok(HoleCourse::UpDip),
            _ => Err("expected strike or up-dip".into()),
        }
    }
}

/// The seam the holes run in.
#[derive(Clone, Debug, Serialize)]
pub struct Seam {
    /// The seam's dip.
    pub dip_deg: f64,
    pub course: HoleCourse,
    /// Each hole's seam thickness is uniform in [low, high] (m).
    pub thickness_low_m: f64,
    pub thickness_high_m: f64,
}

/// The coal's hardness along each hole: f̄·exp(σ·g(y) − σ²/2), g a unit Gaussian process with
/// correlation length ℓ (an Ornstein–Uhlenbeck process sampled at the stations).
#[derive(Clone, Debug, Serialize)]
pub struct HardnessField {
    pub mean_f: f64,
    pub relative_std: f64,
    pub correlation_m: f64,
}

/// A drill-ahead study's setup.
#[derive(Clone, Debug, Serialize)]
pub struct DrillAhead {
    /// The rod section added per vibration run (the paper's rods: 1.5 m).
    pub section_m: f64,
    /// Steps of the path per section: the rod's statics in the hole (with the section's
    /// vibration means) is solved again at each, so that the hole turns smoothly.
    pub steps_per_section: u32,
    /// At most this many sections per hole.
    pub max_sections: u32,
    /// Holes per stabilizer layout.
    pub holes: u32,
    /// Each section's vibration run: its length and settling time (s).
    pub duration_s: f64,
    pub settle_s: f64,
    pub seed: u64,
    /// The first stabilizer's distance from the bit (m; a rod joint sits 0.77 + 1.5·k m from
    /// the face); None: one spacing back, as every other.
    pub first_stabilizer_m: Option<f64>,
    pub steering: SteeringLaw,
    pub seam: Seam,
    pub hardness: HardnessField,
}

impl DrillAhead {
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("section_m", self.section_m),
            ("duration_s", self.duration_s),
            ("steering.bit_length_m", self.steering.bit_length_m),
            ("seam.thickness_low_m", self.seam.thickness_low_m),
            ("hardness.mean_f", self.hardness.mean_f),
            ("hardness.correlation_m", self.hardness.correlation_m),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(name, v, "must be a positive number"));
            }
        }
        if !(self.steering.steerability.is_finite() && self.steering.steerability >= 0.0) {
            return Err(Error::invalid(
                "steering.steerability",
                self.steering.steerability,
                "must be ≥ 0",
            ));
        }
        if self.seam.thickness_high_m < self.seam.thickness_low_m {
            return Err(Error::invalid(
                "seam.thickness_high_m",
                self.seam.thickness_high_m,
                "must be ≥ seam.thickness_low_m",
            ));
        }
        if !self.seam.dip_deg.is_finite() || self.seam.dip_deg.abs() >= 90.0 {
            return Err(Error::invalid(
                "seam.dip_deg",
                self.seam.dip_deg,
                "must be a finite angle under 90°",
            ));
        }
        if self.steps_per_section == 0 {
            return Err(Error::invalid("steps_per_section", 0, "must be ≥ 1"));
        }
        // Each section's run keys its pick perturbations by hole·1000 + section (u32).
        if self.max_sections >= 1000 || self.holes > 4_000_000 {
            return Err(Error::invalid(
                "max_sections / holes",
                format!("{} / {}", self.max_sections, self.holes),
                "must be under 1000 sections and at most 4 000 000 holes",
            ));
        }
        if self.max_sections == 0 || self.holes == 0 {
            return Err(Error::invalid(
                "max_sections / holes",
                format!("{} / {}", self.max_sections, self.holes),
                "must be ≥ 1",
            ));
        }
        Ok(())
    }

    /// Bytes a study of `layouts` stabilizer layouts holds at its peak: every hole's sections,
    /// path and coal, and one section's engine call over all holes still drilling (parameters,
    /// wall centreline, observables) for the rod `base` grown to its longest.
    pub fn peak_bytes(&self, layouts: usize, base: &Params) -> u64 {
        let holes = layouts as u64 * self.holes as u64;
        let sections = self.max_sections as u64;
        let steps = sections * self.steps_per_section as u64 + 1;
        let cell = base.length_m / base.cells as f64;
        let nodes = ((sections as f64 * self.section_m / cell).round() as u64).clamp(4, 128) + 1;
        let per_hole = sections * std::mem::size_of::<Section>() as u64
            + steps * 2 * 3 * 8
            + (sections + 1) * 8
            + crate::sweep::estimate::BYTES_PER_INSTANCE
            + nodes * 2 * 8;
        crate::sweep::estimate::BASE_BYTES + holes * per_hole
    }

    /// Bytes of `drill.json` at most: every section of every hole (about 60 numbers with their
    /// names) and every path step (6 numbers), as JSON text.
    pub fn report_bytes(&self, layouts: usize) -> u64 {
        let holes = layouts as u64 * self.holes as u64;
        let sections = self.max_sections as u64;
        holes * sections * (700 + 6 * 24 * self.steps_per_section as u64)
    }

    /// Every rod the study runs, checked as `sweep` checks its rods before anything runs: the
    /// shortest and the longest, bare and with each layout's stabilizers, in the mean coal and
    /// in the hardest the field gives at three standard deviations. Refuses a step above the
    /// limit or an invalid rod; returns the warnings (implausible values, and an unresolved
    /// friction step where `step_chosen`, as `limits::check`), each once; none for the
    /// parameters the study sets itself (`STUDY_PARAMETERS`: its short first rods are its
    /// choice). `allow_coarse_dt` runs a step above the limit, as in `sweep`.
    pub fn preflight(
        &self,
        base: &Params,
        spacings_m: &[Option<f64>],
        allow_coarse_dt: bool,
        step_chosen: bool,
    ) -> Result<Vec<(&'static str, String)>> {
        self.validate()?;
        let h = &self.hardness;
        let hardest = h.mean_f * (3.0 * h.relative_std - 0.5 * h.relative_std.powi(2)).exp();
        let longest = self.max_sections as f64 * self.section_m;
        let mut warnings: Vec<(&'static str, String)> = vec![];
        for length in [self.section_m, longest] {
            let p = self.rod(base, length)?;
            for &spacing in spacings_m {
                for f in [h.mean_f, hardest] {
                    let q = self.hole_rod(&p, spacing, f)?;
                    let checked = crate::model::limits::check(&q, allow_coarse_dt, step_chosen)?;
                    for w in checked {
                        let ours = STUDY_PARAMETERS.contains(&w.0);
                        if !ours && !warnings.iter().any(|(field, _)| *field == w.0) {
                            warnings.push(w);
                        }
                    }
                }
            }
        }
        Ok(warnings)
    }

    /// Hole `i`'s seam thickness (the same hole index has the same seam in every layout: the
    /// layouts are compared on common random numbers).
    pub(super) fn seam_thickness_m(&self, i: u32) -> f64 {
        let u = rng::unit_f64(rng::block(self.seed, i, rng::stream::DRILL_SEAM, 0));
        let s = &self.seam;
        s.thickness_low_m + u * (s.thickness_high_m - s.thickness_low_m)
    }

    /// Hole `i`'s hardness at stations 0..=max_sections.
    pub(super) fn hardness_along(&self, i: u32) -> Vec<f64> {
        let h = &self.hardness;
        let rho = (-self.section_m / h.correlation_m).exp();
        let normal = |k: u32| {
            let w = rng::block(self.seed, i, rng::stream::DRILL_HARDNESS, k);
            rng::normal_f32(w[0], w[1]) as f64
        };
        let mut g = normal(0);
        (0..=self.max_sections)
            .map(|k| {
                if k > 0 {
                    g = rho * g + (1.0 - rho * rho).sqrt() * normal(k);
                }
                let s = h.relative_std;
                h.mean_f * (s * g - 0.5 * s * s).exp()
            })
            .collect()
    }
}
