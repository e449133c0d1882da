//! What a drill-ahead study gives: each section as simulated, each hole as drilled and why it
//! stopped, and each stabilizer layout's holes with their Monte Carlo summaries.

use serde::Serialize;

use crate::analysis::stats::{summarise, Summary};
use crate::drill::path::HolePath;

/// Why a hole stopped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub enum Stop {
    /// Its deviation across the seam reached the seam's clearance.
    LeftSeam,
    /// It was still in the seam at the study's last section.
    StillInSeam,
    /// A section's vibration run left its physical bounds; the hole is not counted.
    Diverged,
}

/// One section of one hole, as simulated.
#[derive(Clone, Debug, Serialize)]
pub struct Section {
    /// The hole's depth where the section starts, and the rod's length in its vibration run.
    pub depth_m: f64,
    pub rod_length_m: f64,
    pub hardness_f: f64,
    pub weight_on_bit_n: f64,
    pub feed_friction_n: f64,
    /// The rod's and bit's weight along an inclined hole's axis, which the feed lifts (N).
    pub weight_along_n: f64,
    /// The bit's side force on the face (x, z) and its tilt from the hole's axis (rad).
    pub side_force_n: [f64; 2],
    pub tilt_rad: [f64; 2],
    /// The curvature (x, z) of the section's first step, 1/m.
    pub curvature_per_m: [f64; 2],
}

impl Section {
    /// The feed cylinder's load: the bit's weight, the wall's axial friction and, in an inclined
    /// hole, the rod's weight along it.
    pub fn feed_force_n(&self) -> f64 {
        self.weight_on_bit_n + self.feed_friction_n + self.weight_along_n
    }
}

/// One drilled hole.
#[derive(Clone, Debug, Serialize)]
pub struct DrilledHole {
    pub stop: Stop,
    /// Where it left the seam (m); at `StillInSeam` the depth drilled.
    pub depth_m: f64,
    pub seam_clearance_m: f64,
    pub sections: Vec<Section>,
    pub path: HolePath,
}

impl DrilledHole {
    /// Whether the hole counts (its runs stayed within their physical bounds).
    pub fn counted(&self) -> bool {
        self.stop != Stop::Diverged
    }

    /// The feed force's rise from the first section to the last (N), which the pressure gauge's
    /// increment reads: the wall friction's and the weight along the hole's. The weight on bit
    /// varies with the coal along the hole (a stationary field) and has no trend, so it is left
    /// out of the rise rather than let one section's coal set it.
    pub fn feed_rise_n(&self) -> f64 {
        let trend = |s: &Section| s.feed_friction_n + s.weight_along_n;
        match (self.sections.first(), self.sections.last()) {
            (Some(a), Some(b)) => trend(b) - trend(a),
            _ => f64::NAN,
        }
    }
}

/// One stabilizer layout's holes.
#[derive(Clone, Debug, Serialize)]
pub struct DrillGroup {
    pub spacing_m: Option<f64>,
    pub holes: Vec<DrilledHole>,
}

impl DrillGroup {
    /// The holes that did not diverge.
    pub fn counted(&self) -> impl Iterator<Item = &DrilledHole> {
        self.holes.iter().filter(|h| h.counted())
    }

    /// The reachable depth over the counted holes (m); a hole still in the seam counts at the
    /// depth drilled, which makes the mean a lower bound when any is (`censored`).
    pub fn depth(&self) -> Summary {
        summarise(&self.depths())
    }

    /// Each counted hole's depth (m).
    pub fn depths(&self) -> Vec<f64> {
        self.counted().map(|h| h.depth_m).collect()
    }

    pub fn censored(&self) -> usize {
        self.counted()
            .filter(|h| h.stop == Stop::StillInSeam)
            .count()
    }

    pub fn diverged(&self) -> usize {
        self.holes.len() - self.counted().count()
    }

    /// The feed force's rise to the stop over the counted holes (N).
    pub fn feed_rise(&self) -> Summary {
        summarise(&self.feed_rises())
    }

    /// Each counted hole's feed-force rise (N).
    pub fn feed_rises(&self) -> Vec<f64> {
        self.counted().map(|h| h.feed_rise_n()).collect()
    }
}
