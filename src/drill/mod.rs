//! The drill-ahead model (§4 predicted): rods of growing length drilled section by section, each
//! section's rod simulated in the hole drilled so far, whose bit then steers the next section.
//!
//! Per section, for every hole still in the seam (all of a study's groups in one engine call):
//! 1. The rod of the hole's current depth L, its stabilizers every s metres back from the bit
//!    (they are fitted to the rods as the string is made up, so they travel with the bit), the
//!    coal's hardness where the bit is (a random field along the hole), and the hole's
//!    centreline as its wall (`HoleShape`): static equilibrium and a vibration run.
//! 2. The section is drilled in steps (`steps_per_section`): at each the rod, grown to the
//!    bit, is solved statically in the hole so far; the bit's side force on the face (the face
//!    spring times the bit's offset from the hole's centre) and its tilt from the hole's axis,
//!    each static plus the section's vibration mean, give the step's curvature in each plane
//!    (`SteeringLaw`). The steps are short against the bit's length, over which the hole
//!    answers the bit, so the rod's feedback is followed, not overshot.
//! 3. Drilling stops where the hole leaves the seam: its deviation across the seam (which dips
//!    8° across the hole) reaches the seam's clearance around the bit, (t − D)/2 for a seam of
//!    thickness t drawn per hole. The feed force then is the bit's weight plus the wall's
//!    axial friction along the rod (the run's mean), which the drilling pressure reads.

pub mod economy;
pub mod holes;
pub mod path;
pub mod steering;

pub use holes::{DrillGroup, DrilledHole, Section, Stop};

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
];

use rayon::prelude::*;
use serde::Serialize;

use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::model::rod::RodMatrices;
use crate::model::statics;
use crate::rng;
use crate::setup::Tables;
use crate::Params;
use path::HolePath;
use steering::SteeringLaw;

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

/// The bit as the steering law reads it.
struct BitState {
    weight_n: f64,
    side_force_n: [f64; 2],
    tilt_rad: [f64; 2],
    curvature_per_m: [f64; 2],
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
    fn seam_thickness_m(&self, i: u32) -> f64 {
        let u = rng::unit_f64(rng::block(self.seed, i, rng::stream::DRILL_SEAM, 0));
        let s = &self.seam;
        s.thickness_low_m + u * (s.thickness_high_m - s.thickness_low_m)
    }

    /// Hole `i`'s hardness at stations 0..=max_sections.
    fn hardness_along(&self, i: u32) -> Vec<f64> {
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

    /// Drills `holes` holes with each stabilizer layout of `spacings_m` (None: no stabilizers)
    /// from the rod `base` (its length and stabilizers replaced per section); `observer` is
    /// told the section runs done after each section (out of the most, every hole to the end)
    /// and may stop the study between batches.
    pub fn run(
        &self,
        engine: &Engine,
        base: &Params,
        spacings_m: &[Option<f64>],
        observer: &dyn crate::progress::Observer,
    ) -> Result<Vec<DrillGroup>> {
        self.validate()?;
        // Every hole drilled to the last section: the most section runs the study can take.
        let most = (spacings_m.len() * self.holes as usize * self.max_sections as usize) as u64;
        let mut ran = 0u64;
        // The angle the seam's plane makes with the hole's sideways direction.
        let dip = match self.seam.course {
            HoleCourse::Strike => self.seam.dip_deg.to_radians(),
            HoleCourse::UpDip => 0.0,
        };
        let step_m = self.section_m / self.steps_per_section as f64;
        struct Drilling {
            group: usize,
            hole: u32,
            hardness: Vec<f64>,
            clearance_m: f64,
            path: HolePath,
            sections: Vec<Section>,
            stop: Option<(Stop, f64)>,
        }
        let mut all: Vec<Drilling> = (0..spacings_m.len())
            .flat_map(|g| (0..self.holes).map(move |i| (g, i)))
            .map(|(group, hole)| Drilling {
                group,
                hole,
                hardness: self.hardness_along(hole),
                clearance_m: 0.5 * (self.seam_thickness_m(hole) - base.bit_diameter_m),
                path: HolePath::collar(step_m),
                sections: vec![],
                stop: None,
            })
            .collect();
        for d in &all {
            if d.clearance_m <= 0.0 {
                return Err(Error::invalid(
                    "seam.thickness_low_m",
                    self.seam.thickness_low_m,
                    "the seam must be thicker than the bit",
                ));
            }
        }
        for k in 1..=self.max_sections {
            // Section k drills from depth (k − 1)·h with the rod that reaches it (the first
            // rod, in a hole not yet started, lies along the design line).
            let depth = (k - 1) as f64 * self.section_m;
            let length = depth.max(self.section_m);
            // The hardness field's station at the section's start.
            let station = k as usize - 1;
            let p = self.rod(base, length)?;
            let tables = Tables::<f32>::new(&p);
            let mut params = vec![];
            let mut holes = vec![];
            for d in all.iter().filter(|d| d.stop.is_none()) {
                let q = self.hole_rod(&p, spacings_m[d.group], d.hardness[station])?;
                // The same hole index draws the same pick perturbations in every layout.
                params.push(InstanceParams::new(&q, self.seed, d.hole * 1000 + k));
                holes.push(HoleShape::along(&tables.rod.node_y, |y| {
                    (d.path.x.offset_at(y), d.path.z.offset_at(y))
                }));
            }
            if params.is_empty() {
                break;
            }
            let observed = engine.run_in_holes(
                &tables,
                &params,
                &holes,
                &crate::progress::Stage::untracked(observer),
            )?;
            // The holes still drilling, in the order they were run.
            let mut stepping: Vec<(&mut Drilling, &crate::observe::Observables)> = all
                .iter_mut()
                .filter(|d| d.stop.is_none())
                .zip(&observed)
                .collect();
            stepping
                .par_iter_mut()
                .try_for_each(|(d, o)| -> Result<()> {
                    if o.diverged() {
                        d.stop = Some((Stop::Diverged, length));
                        return Ok(());
                    }
                    let vibration = [
                        [1e-3 * o.mean_bit_offset_x_mm, 1e-3 * o.mean_bit_tilt_x_mrad],
                        [1e-3 * o.mean_bit_offset_z_mm, 1e-3 * o.mean_bit_tilt_z_mrad],
                    ];
                    let hardness = d.hardness[station];
                    let spacing = spacings_m[d.group];
                    let weight_along = (p.mass_per_m() * p.length_m + p.bit_mass_kg)
                        * p.gravity_m_s2
                        * p.incline_deg.to_radians().sin();
                    for step in 0..self.steps_per_section {
                        let at = depth + step as f64 * step_m;
                        let bit =
                            self.bit_in_hole(base, &d.path, at, spacing, hardness, vibration)?;
                        if step == 0 {
                            d.sections.push(Section {
                                depth_m: depth,
                                rod_length_m: length,
                                hardness_f: hardness,
                                weight_on_bit_n: bit.weight_n,
                                feed_friction_n: o.mean_feed_friction_n,
                                weight_along_n: weight_along,
                                side_force_n: bit.side_force_n,
                                tilt_rad: bit.tilt_rad,
                                curvature_per_m: bit.curvature_per_m,
                            });
                        }
                        d.path.x.advance(bit.curvature_per_m[0]);
                        d.path.z.advance(bit.curvature_per_m[1]);
                        if let Some(y) = d.path.leaves_seam_in_last_step(dip, d.clearance_m) {
                            d.stop = Some((Stop::LeftSeam, y));
                            return Ok(());
                        }
                    }
                    Ok(())
                })?;
            observer.say(&format!(
                "  drill-ahead: section {k} ({length:.1} m), {} holes drilling",
                observed.len()
            ));
            ran += observed.len() as u64;
            let diverged = all
                .iter()
                .filter(|d| matches!(d.stop, Some((Stop::Diverged, _))))
                .count() as u64;
            observer.tick(&crate::progress::Tick {
                stage: "drill-ahead (section runs at most)",
                done: ran,
                total: most,
                diverged,
                chunk: None,
            });
        }
        let mut groups: Vec<DrillGroup> = spacings_m
            .iter()
            .map(|&s| DrillGroup {
                spacing_m: s,
                holes: vec![],
            })
            .collect();
        for d in all {
            // A hole not stopped by the last section is still in the seam at the depth drilled.
            let (stop, depth) = d.stop.unwrap_or((Stop::StillInSeam, d.path.depth_m()));
            groups[d.group].holes.push(DrilledHole {
                stop,
                depth_m: depth,
                seam_clearance_m: d.clearance_m,
                sections: d.sections,
                path: d.path,
            });
        }
        Ok(groups)
    }

    /// The rod of `length_m` drilled so far: cells of about `base`'s length, one measure point
    /// at mid-length, the section's run length.
    pub fn rod(&self, base: &Params, length_m: f64) -> Result<Params> {
        let mut p = base.clone();
        let cell = base.length_m / base.cells as f64;
        p.length_m = length_m;
        p.cells = ((length_m / cell).round() as u32).clamp(4, 128);
        p.measure_points_m = vec![0.5 * length_m];
        p.stabilizer_spacing_m = None;
        p.stabilizer_positions_m = None;
        p.incline_deg = match self.seam.course {
            HoleCourse::Strike => 0.0,
            HoleCourse::UpDip => self.seam.dip_deg,
        };
        p.hardness_f = self.hardness.mean_f;
        p.duration_s = self.duration_s;
        p.settle_s = self.settle_s;
        p.validate()?;
        Ok(p)
    }

    /// The bit of the rod reaching depth `at` in `path` (the rod at least a section long, with
    /// stabilizers every `spacing_m` back from the bit, coal at `hardness_f`), solved statically
    /// in the hole with the section's vibration means (per plane: bit offset, tilt) added.
    fn bit_in_hole(
        &self,
        base: &Params,
        path: &HolePath,
        at: f64,
        spacing_m: Option<f64>,
        hardness_f: f64,
        vibration: [[f64; 2]; 2],
    ) -> Result<BitState> {
        let length = at.max(self.section_m);
        let q = self.hole_rod(&self.rod(base, length)?, spacing_m, hardness_f)?;
        let rod = RodMatrices::new(&q);
        let ip = InstanceParams::new(&q, self.seed, 0);
        let hole = HoleShape::along(&rod.node_y, |y| (path.x.offset_at(y), path.z.offset_at(y)));
        let eq = statics::lateral_equilibrium(&q, &rod, &ip, &hole);
        let bit = rod.nodes - 1;
        let weight = ip.bit_weight_n as f64;
        // The bit's gauge rests on the hole it cut and carries the bit's own weight (z only);
        // what presses the face sideways is the rod's load on the bit.
        let carried = [
            0.0,
            q.bit_mass_kg * q.gravity_m_s2 * q.incline_deg.to_radians().cos(),
        ];
        let mut out = BitState {
            weight_n: weight,
            side_force_n: [0.0; 2],
            tilt_rad: [0.0; 2],
            curvature_per_m: [0.0; 2],
        };
        for (k, (u, plane, centre)) in [
            (&eq.x, &path.x, hole.x_m[bit]),
            (&eq.z, &path.z, hole.z_m[bit]),
        ]
        .into_iter()
        .enumerate()
        {
            let [offset, tilt] = vibration[k];
            let side =
                q.face_lateral_stiffness_n_per_m * (u[2 * bit] + offset - centre) + carried[k];
            let tilt = u[2 * bit + 1] + tilt - plane.slope_at(length);
            out.side_force_n[k] = side;
            out.tilt_rad[k] = tilt;
            out.curvature_per_m[k] = self.steering.curvature(tilt, side, weight);
        }
        Ok(out)
    }

    /// One hole's rod: stabilizers every `spacing_m` back from the bit, the coal at `hardness_f`.
    fn hole_rod(&self, p: &Params, spacing_m: Option<f64>, hardness_f: f64) -> Result<Params> {
        let mut q = p.clone();
        q.hardness_f = hardness_f;
        if let Some(s) = spacing_m {
            let first = self.first_stabilizer_m.unwrap_or(s);
            let mut at: Vec<f64> = (0..)
                .map(|j| p.length_m - first - j as f64 * s)
                .take_while(|&y| y > 0.0)
                .collect();
            at.reverse();
            q.stabilizer_positions_m = Some(at);
        }
        q.validate()?;
        Ok(q)
    }
}
