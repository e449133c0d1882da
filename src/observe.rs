//! Per-instance observables (docs/MODEL.md, "What each instance reports"), accumulated while
//! stepping so that nothing but these numbers leaves the device.

use serde::{Deserialize, Serialize};

/// Lane 0's state at one sampled step: one row of `timeseries.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    pub time_s: f64,
    /// Per measure point: x, z (m, from the straight hole's axis: time series are recorded in
    /// straight holes only, `Engine::run_in_holes` records none), radius about the static
    /// position (m), axial vibration velocity (m/s).
    pub points: Vec<[f64; 4]>,
    pub bit_speed_ratio: f64,
}

/// What one measure point reports after the settling time.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointObservables {
    pub max_radius_mm: f64,
    pub mean_radius_mm: f64,
    pub radius_variance_mm2: f64,
    pub peak_axial_velocity_mm_s: f64,
    /// Zero crossings of the axial vibration velocity (the physical velocity less the nominal
    /// feed) over twice the observed time: its dominant frequency. The signal's mean is zero up
    /// to the axial offset's change over the observed time divided by that time (the rod
    /// advances at the feed), so zero crossings are its mean crossings.
    pub axial_frequency_hz: f64,
    /// Free→contact transitions at the nearest node after the settling time; a node already
    /// on the wall when observation starts has made no impact.
    pub impacts: f64,
    pub contact_fraction: f64,
    pub peak_normal_force_n: f64,
}

/// Everything one instance reports.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Observables {
    pub points: Vec<PointObservables>,
    /// Largest vibration radius at any rod node (the spacing study's "anywhere").
    pub max_radius_any_mm: f64,
    pub max_penetration_mm: f64,
    /// Standard deviation of ω_bit/Ω.
    pub bit_speed_fluctuation: f64,
    /// Smallest ω_bit/Ω (stick–slip indicator).
    pub min_bit_speed_ratio: f64,
    /// Fraction of time the bit was off the face (δ ≤ 0).
    pub bit_bounce_fraction: f64,
    /// Time mean of the wall's axial friction along the whole rod, resisting the feed (N): what
    /// the feed cylinder pushes against besides the bit (the field model's input).
    #[serde(default)]
    pub mean_feed_friction_n: f64,
    /// Time mean of the sum of the wall's normal forces over the rod's nodes (N).
    #[serde(default)]
    pub mean_total_normal_force_n: f64,
    /// Time means of the bit's lateral offset from its static position (mm) and of its tilt
    /// from its static tilt (mrad), in the x and z planes: the vibration's share of the bit's
    /// side force on the face (the face spring times the offset) and of its axis' direction,
    /// which the drill-ahead model adds to the static ones.
    #[serde(default)]
    pub mean_bit_offset_x_mm: f64,
    #[serde(default)]
    pub mean_bit_offset_z_mm: f64,
    #[serde(default)]
    pub mean_bit_tilt_x_mrad: f64,
    #[serde(default)]
    pub mean_bit_tilt_z_mrad: f64,
    /// When the state left its physical bounds (non-finite, or penetration past
    /// `DIVERGENCE_YIELD_MULTIPLE` wall yields): the instance stopped there and every other
    /// observable is meaningless. None: it stayed healthy.
    #[serde(default)]
    pub diverged_at_s: Option<f64>,
}

/// A named observable: its name (the instance table's column, a study's output) and how it is
/// read.
pub type Named<T> = (&'static str, fn(&T) -> f64);

/// A measure point's observables by name, in the instance table's order.
pub const POINT_FIELDS: [Named<PointObservables>; 8] = [
    ("max_radius_mm", |p| p.max_radius_mm),
    ("mean_radius_mm", |p| p.mean_radius_mm),
    ("radius_variance_mm2", |p| p.radius_variance_mm2),
    ("peak_axial_velocity_mm_s", |p| p.peak_axial_velocity_mm_s),
    ("axial_frequency_hz", |p| p.axial_frequency_hz),
    ("impacts", |p| p.impacts),
    ("contact_fraction", |p| p.contact_fraction),
    ("peak_normal_force_n", |p| p.peak_normal_force_n),
];

/// The rod-wide observables by name, in the instance table's order.
pub const ROD_FIELDS: [Named<Observables>; 11] = [
    ("max_radius_any_mm", |o| o.max_radius_any_mm),
    ("max_penetration_mm", |o| o.max_penetration_mm),
    ("bit_speed_fluctuation", |o| o.bit_speed_fluctuation),
    ("min_bit_speed_ratio", |o| o.min_bit_speed_ratio),
    ("bit_bounce_fraction", |o| o.bit_bounce_fraction),
    ("mean_feed_friction_n", |o| o.mean_feed_friction_n),
    ("mean_total_normal_force_n", |o| o.mean_total_normal_force_n),
    ("mean_bit_offset_x_mm", |o| o.mean_bit_offset_x_mm),
    ("mean_bit_offset_z_mm", |o| o.mean_bit_offset_z_mm),
    ("mean_bit_tilt_x_mrad", |o| o.mean_bit_tilt_x_mrad),
    ("mean_bit_tilt_z_mrad", |o| o.mean_bit_tilt_z_mrad),
];

impl PointObservables {
    /// The field named as in `POINT_FIELDS`, to write into.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "max_radius_mm" => &mut self.max_radius_mm,
            "mean_radius_mm" => &mut self.mean_radius_mm,
            "radius_variance_mm2" => &mut self.radius_variance_mm2,
            "peak_axial_velocity_mm_s" => &mut self.peak_axial_velocity_mm_s,
            "axial_frequency_hz" => &mut self.axial_frequency_hz,
            "impacts" => &mut self.impacts,
            "contact_fraction" => &mut self.contact_fraction,
            "peak_normal_force_n" => &mut self.peak_normal_force_n,
            _ => return None,
        })
    }
}

/// Whether a rod passed the spacing study's radius limit anywhere, from whether it diverged and
/// its largest radius (a record's fields or a table row's cells). A diverged rod counts as
/// exceeding: the conservative choice, the same in every study.
pub fn exceeds(diverged: bool, max_radius_any_mm: f64, radius_limit_mm: f64) -> bool {
    diverged || max_radius_any_mm > radius_limit_mm
}

impl Observables {
    /// The rod-wide field named as in `ROD_FIELDS`, to write into.
    pub fn field_mut(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "max_radius_any_mm" => &mut self.max_radius_any_mm,
            "max_penetration_mm" => &mut self.max_penetration_mm,
            "bit_speed_fluctuation" => &mut self.bit_speed_fluctuation,
            "min_bit_speed_ratio" => &mut self.min_bit_speed_ratio,
            "bit_bounce_fraction" => &mut self.bit_bounce_fraction,
            "mean_feed_friction_n" => &mut self.mean_feed_friction_n,
            "mean_total_normal_force_n" => &mut self.mean_total_normal_force_n,
            "mean_bit_offset_x_mm" => &mut self.mean_bit_offset_x_mm,
            "mean_bit_offset_z_mm" => &mut self.mean_bit_offset_z_mm,
            "mean_bit_tilt_x_mrad" => &mut self.mean_bit_tilt_x_mrad,
            "mean_bit_tilt_z_mrad" => &mut self.mean_bit_tilt_z_mrad,
            _ => return None,
        })
    }
}

/// A state whose penetration passes this many wall yields (ΔM) is diverged: the capped wall
/// force can no longer hold the rod, so the model is outside its validity (normal runs stay
/// under one yield).
pub const DIVERGENCE_YIELD_MULTIPLE: f64 = 10.0;

impl Observables {
    pub fn diverged(&self) -> bool {
        self.diverged_at_s.is_some()
    }

    /// Whether the rod passed the spacing study's radius limit anywhere (`exceeds`).
    pub fn exceeds(&self, radius_limit_mm: f64) -> bool {
        exceeds(self.diverged(), self.max_radius_any_mm, radius_limit_mm)
    }
}

/// Whether one lane's state has left its bounds: any probe non-finite (a NaN or ∞ anywhere in
/// a system spreads through its banded solve to every DOF, so one DOF per system shows it), or
/// the largest penetration past `bound` or non-finite. The WGSL `state_diverged` is its twin.
pub fn state_diverged<R: crate::real::Real>(
    probes: [R; 4],
    worst_penetration: R,
    bound: R,
) -> bool {
    probes.iter().any(|p| !p.is_finite())
        || !worst_penetration.is_finite()
        || worst_penetration > bound
}

/// Accumulator slots per measure point, in order; the GPU's observables buffer uses the same.
pub mod slot {
    pub const RADIUS_MAX: usize = 0;
    pub const RADIUS_MEAN: usize = 1;
    pub const RADIUS_M2: usize = 2;
    pub const AXIAL_PEAK: usize = 3;
    pub const AXIAL_LAST: usize = 4;
    pub const AXIAL_CROSSINGS: usize = 5;
    pub const IMPACTS: usize = 6;
    pub const CONTACT_STEPS: usize = 7;
    pub const IN_CONTACT: usize = 8;
    pub const NORMAL_PEAK: usize = 9;
    /// What the f32 rounding dropped from the radius's running mean and squared deviations
    /// (Kahan's compensation: the sum is the slot less this; `compensated_add`).
    pub const RADIUS_MEAN_LOST: usize = 10;
    pub const RADIUS_M2_LOST: usize = 11;
    pub const PER_POINT: usize = 12;
    // Global slots, after the points.
    pub const RADIUS_ANY_MAX: usize = 0;
    pub const PENETRATION_MAX: usize = 1;
    pub const SPEED_MEAN: usize = 2;
    pub const SPEED_M2: usize = 3;
    pub const SPEED_MIN: usize = 4;
    pub const BOUNCE_STEPS: usize = 5;
    pub const FRICTION_MEAN: usize = 6;
    pub const NORMAL_SUM_MEAN: usize = 7;
    /// Time means of the bit's lateral offset from its static position (x, z) and of its tilt
    /// (the rotation of its lateral DOFs, x and z planes).
    pub const BIT_OFFSET_X_MEAN: usize = 8;
    pub const BIT_OFFSET_Z_MEAN: usize = 9;
    pub const BIT_TILT_X_MEAN: usize = 10;
    pub const BIT_TILT_Z_MEAN: usize = 11;
    /// The step at which the state diverged (0: healthy).
    pub const DIVERGED_STEP: usize = 12;
    /// The compensations of the running sums above, in their order.
    pub const SPEED_MEAN_LOST: usize = 13;
    pub const SPEED_M2_LOST: usize = 14;
    pub const FRICTION_MEAN_LOST: usize = 15;
    pub const NORMAL_SUM_MEAN_LOST: usize = 16;
    pub const BIT_OFFSET_X_MEAN_LOST: usize = 17;
    pub const BIT_OFFSET_Z_MEAN_LOST: usize = 18;
    pub const BIT_TILT_X_MEAN_LOST: usize = 19;
    pub const BIT_TILT_Z_MEAN_LOST: usize = 20;
    pub const GLOBAL: usize = 21;
}

/// Kahan's compensated sum: adds `x` to `sum`, with `lost` carrying what the rounding of earlier
/// additions dropped (the exact sum is close to sum − lost). Over 4·10⁵ steps a plain f32 running
/// sum drifts by a few per cent; this keeps it to f32's own precision (tests/accumulators.rs).
/// The WGSL `compensated_add` is its twin; Rust never reassociates floats, while shader compilers
/// may (lavapipe folds (t − sum) − y to zero), so the WGSL multiplies t by a 1.0 it cannot see.
#[inline(always)]
pub fn compensated_add<R: crate::real::Real>(sum: R, lost: R, x: R) -> (R, R) {
    let y = x - lost;
    let t = sum + y;
    (t, (t - sum) - y)
}

/// Accumulator count for `points` measure points.
pub fn slots(points: usize) -> usize {
    points * slot::PER_POINT + slot::GLOBAL
}

/// Initial accumulator values (maxima start at 0, the minimum at +∞ as f32::MAX).
pub fn initial_slots(points: usize) -> Vec<f64> {
    let mut v = vec![0.0; slots(points)];
    v[points * slot::PER_POINT + slot::SPEED_MIN] = f32::MAX as f64;
    v
}

/// Turns one instance's accumulators (SI) into its observables.
pub fn finish(acc: &[f64], points: usize, observed_steps: u32, dt: f64) -> Observables {
    let n = observed_steps.max(1) as f64;
    let duration = n * dt;
    let g = points * slot::PER_POINT;
    // A compensated slot's value: the sum less what its rounding dropped.
    let sum = |at: usize, lost: usize| acc[at] - acc[lost];
    Observables {
        points: (0..points)
            .map(|p| {
                let a = &acc[p * slot::PER_POINT..(p + 1) * slot::PER_POINT];
                let b = p * slot::PER_POINT;
                PointObservables {
                    max_radius_mm: 1e3 * a[slot::RADIUS_MAX],
                    mean_radius_mm: 1e3 * sum(b + slot::RADIUS_MEAN, b + slot::RADIUS_MEAN_LOST),
                    radius_variance_mm2: 1e6 * sum(b + slot::RADIUS_M2, b + slot::RADIUS_M2_LOST)
                        / n,
                    peak_axial_velocity_mm_s: 1e3 * a[slot::AXIAL_PEAK],
                    axial_frequency_hz: a[slot::AXIAL_CROSSINGS] / (2.0 * duration),
                    impacts: a[slot::IMPACTS],
                    contact_fraction: a[slot::CONTACT_STEPS] / n,
                    peak_normal_force_n: a[slot::NORMAL_PEAK],
                }
            })
            .collect(),
        max_radius_any_mm: 1e3 * acc[g + slot::RADIUS_ANY_MAX],
        max_penetration_mm: 1e3 * acc[g + slot::PENETRATION_MAX],
        bit_speed_fluctuation: (sum(g + slot::SPEED_M2, g + slot::SPEED_M2_LOST) / n).sqrt(),
        min_bit_speed_ratio: acc[g + slot::SPEED_MIN],
        bit_bounce_fraction: acc[g + slot::BOUNCE_STEPS] / n,
        mean_feed_friction_n: sum(g + slot::FRICTION_MEAN, g + slot::FRICTION_MEAN_LOST),
        mean_total_normal_force_n: sum(g + slot::NORMAL_SUM_MEAN, g + slot::NORMAL_SUM_MEAN_LOST),
        mean_bit_offset_x_mm: 1e3
            * sum(
                g + slot::BIT_OFFSET_X_MEAN,
                g + slot::BIT_OFFSET_X_MEAN_LOST,
            ),
        mean_bit_offset_z_mm: 1e3
            * sum(
                g + slot::BIT_OFFSET_Z_MEAN,
                g + slot::BIT_OFFSET_Z_MEAN_LOST,
            ),
        mean_bit_tilt_x_mrad: 1e3 * sum(g + slot::BIT_TILT_X_MEAN, g + slot::BIT_TILT_X_MEAN_LOST),
        mean_bit_tilt_z_mrad: 1e3 * sum(g + slot::BIT_TILT_Z_MEAN, g + slot::BIT_TILT_Z_MEAN_LOST),
        diverged_at_s: (acc[g + slot::DIVERGED_STEP] > 0.0)
            .then(|| acc[g + slot::DIVERGED_STEP] * dt),
    }
}
