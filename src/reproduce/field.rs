//! §4's field experiment as a drill-ahead model (`crate::drill`): each group's holes are
//! drilled section by section with its stabilizer layout, each section's rod simulated in the
//! hole drilled so far, and a hole stops where it leaves the seam. The bit's lateral
//! steerability χ is fitted so that group 4 (no stabilizers) reaches its 27 m on average, and
//! the feed cylinder's area so that group 4's feed-force rise reads its 7 MPa (`calibrate.rs`);
//! groups 1–3's depths and increments are predictions, each with a Monte Carlo interval over
//! its holes.

use serde::Serialize;

use crate::analysis::stats::MeanCi;
use crate::backend::Engine;
use crate::drill::steering::{SteeringLaw, TiltWeight};
use crate::drill::{DrillAhead, DrillGroup, HardnessField, HoleCourse, Seam};
use crate::error::Result;
use crate::progress::Observer;
use crate::reproduce::paper;
use crate::Params;

/// How the field runs are sized.
#[derive(Clone, Debug, Serialize)]
pub struct FieldModel {
    /// At most this many 1.5 m sections per hole.
    pub max_sections: u32,
    /// Holes per stabilizer layout.
    pub holes: u32,
    /// Each section's vibration run.
    pub duration_s: f64,
    pub settle_s: f64,
    /// Static steps per section (`DrillAhead::steps_per_section`).
    pub steps_per_section: u32,
    pub seed: u64,
    /// Along the seam's strike (the default) or up its dip.
    pub course: HoleCourse,
    /// The steering law's tilt weight w (`SteeringLaw::tilt_weight`; 1 as calibrated).
    pub tilt_weight: TiltWeight,
    /// The first stabilizer's distance from the bit (m); None: one spacing back, as the others.
    pub first_stabilizer_m: Option<f64>,
}

/// The field's stated physical values (not fitted): the paper's seam (8° dip, 0.6–0.8 m thick)
/// and bit length (0.77 m), and the coal's hardness field around the paper's f = 2.5 (a
/// relative spread of 15 %, like the pick loads', correlated over two rods, 3 m: assumed).
pub fn drill_ahead(m: &FieldModel, steerability: f64) -> DrillAhead {
    DrillAhead {
        section_m: paper::FIELD_SECTION_M,
        steps_per_section: m.steps_per_section,
        max_sections: m.max_sections,
        holes: m.holes,
        duration_s: m.duration_s,
        settle_s: m.settle_s,
        seed: m.seed,
        first_stabilizer_m: m.first_stabilizer_m,
        steering: SteeringLaw {
            steerability,
            bit_length_m: 0.77,
            tilt_weight: m.tilt_weight.at(steerability),
        },
        seam: Seam {
            dip_deg: 8.0,
            course: m.course,
            thickness_low_m: 0.6,
            thickness_high_m: 0.8,
        },
        hardness: HardnessField {
            mean_f: paper::FIELD_HARDNESS,
            relative_std: 0.15,
            correlation_m: 3.0,
        },
    }
}

/// The field's rod: the paper preset with the calibrated cutting law (the drill-ahead model sets
/// its incline from the holes' course).
pub fn field_rod(specific_energy_ratio: f64) -> Result<Params> {
    let mut p = Params::paper();
    p.hardness_f = paper::FIELD_HARDNESS;
    p.specific_energy_ratio = specific_energy_ratio;
    p.validate()?;
    Ok(p)
}

impl FieldModel {
    pub fn max_length_m(&self) -> f64 {
        self.max_sections as f64 * paper::FIELD_SECTION_M
    }

    /// The holes of every layout in `spacings_m` at steerability χ, with the rod `rod`
    /// (`field_rod`, or one changed from it).
    pub fn drill(
        &self,
        engine: &Engine,
        rod: &Params,
        steerability: f64,
        spacings_m: &[Option<f64>],
        observer: &dyn Observer,
    ) -> Result<Vec<DrillGroup>> {
        drill_ahead(self, steerability).run(engine, rod, spacings_m, observer)
    }
}

/// One group's prediction.
#[derive(Clone, Debug, Serialize)]
pub struct FieldPrediction {
    pub spacing_m: Option<f64>,
    /// Where the holes left the seam (m): a lower bound when any is `censored`.
    pub depth_m: MeanCi,
    pub holes: usize,
    /// Holes still in the seam at the last section, and holes whose run diverged (left out).
    pub censored: usize,
    pub diverged: usize,
    /// The feed force's rise from the first section to the stop (N) and the drilling
    /// pressure's increment it gives on the calibrated cylinder (MPa).
    pub feed_rise_n: MeanCi,
    pub pressure_increment_mpa: MeanCi,
}

/// Group `g`'s prediction on a cylinder of `area_m2`.
pub fn predict(g: &DrillGroup, area_m2: f64) -> FieldPrediction {
    let rise = MeanCi::of(&g.feed_rises());
    FieldPrediction {
        spacing_m: g.spacing_m,
        depth_m: MeanCi::of(&g.depths()),
        holes: g.holes.len(),
        censored: g.censored(),
        diverged: g.diverged(),
        feed_rise_n: rise,
        pressure_increment_mpa: rise.scaled(1e-6 / area_m2),
    }
}
