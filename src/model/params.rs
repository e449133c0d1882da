//! Every physical and numerical value of one rod instance, in SI units, with the paper preset.
//!
//! The names are the JSON names of `summary.json`'s `parameters` and the keys of `--set` and of
//! sweep files, so a value has one name everywhere.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

pub use crate::integrate::scheme::Integrator;

/// All inputs of one rod instance. Defaults are the `paper` preset; docs/MODEL.md ("How each
/// part enters") gives the values the paper does not.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    // Rod (Table 1 and §3).
    pub length_m: f64,
    pub cells: u32,
    pub shear_modulus_pa: f64,
    pub polar_moment_m4: f64,
    pub density_kg_m3: f64,
    pub bit_inertia_kg_m2: f64,
    /// Table 1's "damping c": a stiffness-proportional coefficient, C = c·K (eq. 6).
    pub damping_s: f64,
    // Assumed rod values.
    pub young_modulus_pa: f64,
    pub area_m2: f64,
    pub flight_mass_kg_per_m: f64,
    pub bit_mass_kg: f64,
    pub bit_diameter_m: f64,
    pub rod_diameter_m: f64,
    pub drive_torsional_stiffness_n_m_per_rad: f64,
    pub drive_axial_stiffness_n_per_m: f64,
    pub face_lateral_stiffness_n_per_m: f64,
    /// The face's rotational restraint of the bit (N·m/rad): 0 a pinned bit (the paper's, free
    /// to rotate), a large value (1e12) one clamped by its full-gauge body.
    #[serde(default)]
    pub bit_rotational_stiffness_n_m_per_rad: f64,
    /// Whether the axial force's geometric stiffness acts on the lateral beam (beam-column):
    /// the compression of each element, from the axial state, times its consistent geometric
    /// matrix on the rod's deflection. On by default (the weight on bit is the first-order
    /// steering load of BHA theory); `false` deletes the load's lateral effect, kept only to
    /// compare with a plain beam.
    #[serde(default = "on_by_default")]
    pub geometric_stiffness: bool,
    // Drive and seam.
    pub rotary_speed_rpm: f64,
    pub feed_speed_m_per_min: f64,
    pub spin_up_s: f64,
    pub incline_deg: f64,
    pub gravity_m_s2: f64,
    /// Depth of the hole the rod stands in (m); `null` (None): the whole rod is in the hole.
    /// The rod's first `length_m − hole_depth_m` from the drive end stand outside, a free span
    /// without wall contact (the paper's §3: a 40 m hole, a 48.2 m rod).
    #[serde(default)]
    pub hole_depth_m: Option<f64>,
    // Coal and bit–coal law.
    pub hardness_f: f64,
    /// The bit–coal law: `depth_of_cut` (the default), `prescribed` or `rate`
    /// (docs/MODEL.md, "The bit on the coal face").
    #[serde(default)]
    pub bit_law: BitLaw,
    /// Bins per revolution of each rod's rock-surface profile (the `depth_of_cut` law).
    #[serde(default = "default_profile_bins")]
    pub rock_profile_bins: u32,
    /// Wear-flat length ℓ of the bit's frictional contact: W_f = a·ℓ·σ (`depth_of_cut`).
    #[serde(default = "default_wear_flat")]
    pub wear_flat_length_m: f64,
    /// Contact strength σ of the wear flats over σ_c.
    #[serde(default = "one")]
    pub contact_strength_ratio: f64,
    /// μ·γ of the wear flats' friction: T_f = ½·μγ·a·W_f.
    #[serde(default = "default_bit_friction")]
    pub bit_friction_coefficient: f64,
    /// Intrinsic specific energy over uniaxial strength, ε/σ_c (calibrated to the drive power).
    pub specific_energy_ratio: f64,
    /// Detournay's ζ: weight on bit over (ε·a·δ).
    pub cutting_force_ratio: f64,
    pub picks: u32,
    pub pick_radius_outer_m: f64,
    pub pick_radius_inner_m: f64,
    /// Radial (eq. 9) force of a pick over its tangential cutting force.
    pub pick_radial_force_ratio: f64,
    /// Standard deviation of the relative pick-load perturbation ξ_j.
    pub perturbation_std: f64,
    pub perturbation_correlation_s: f64,
    // Wall contact (gap element).
    pub clearance_m: f64,
    /// Wall stiffness per node and per unit of hardness f: k_w = this · f.
    pub wall_stiffness_per_hardness_n_per_m: f64,
    pub wall_damping_ratio: f64,
    /// ΔM: the wall's largest elastic deformation; past it the wall yields (force capped).
    pub wall_yield_m: f64,
    pub wall_friction: f64,
    pub axial_friction: f64,
    pub friction_regularisation_m_s: f64,
    /// Whether the regularised friction's slope in each chain's own speed is taken implicitly
    /// (per-lane pivots in the torsional and axial sweeps), which resolves its 2·10⁻⁵ s time
    /// scale at any step; `false` is the explicit friction of the builds before it
    /// (docs/VALIDATION.md, "The friction, implicit").
    #[serde(default = "implicit_by_default")]
    pub implicit_friction: bool,
    // Stabilizers.
    /// Spacing from the drive end; `null` (None) means no stabilizers.
    pub stabilizer_spacing_m: Option<f64>,
    /// An explicit layout instead of a uniform spacing: stabilizer positions from the drive end
    /// in m, ascending; each sits on the node that starts its cell (see `model::stabilizer`).
    #[serde(default)]
    pub stabilizer_positions_m: Option<Vec<f64>>,
    pub stabilizer_oversize_m: f64,
    pub stabilizer_stiffness_n_per_m: f64,
    pub stabilizer_friction: f64,
    // Numerics and observation.
    pub integrator: Integrator,
    pub duration_s: f64,
    pub dt_s: f64,
    pub settle_s: f64,
    pub measure_points_m: Vec<f64>,
}

/// A file that does not name the switch gets today's scheme.
fn implicit_by_default() -> bool {
    true
}

fn on_by_default() -> bool {
    true
}

fn one() -> f64 {
    1.0
}

/// 128 bins: the profile's linear interpolation then puts the delay's phase error at
/// the chatter frequency well under the regenerative test's margin (docs/MODEL.md).
fn default_profile_bins() -> u32 {
    128
}

/// A worn pick's flat (docs/MODEL.md, "The bit on the coal face").
fn default_wear_flat() -> f64 {
    WEAR_FLAT_M
}

fn default_bit_friction() -> f64 {
    BIT_FRICTION
}

const WEAR_FLAT_M: f64 = 1.0e-3;
const BIT_FRICTION: f64 = 0.6;

/// Fewest and most bins of the rock-surface profile (the GPU state reserves the most).
pub const MIN_PROFILE_BINS: u32 = 16;
pub const MAX_PROFILE_BINS: u32 = 512;

/// The bit–coal law (docs/MODEL.md, "The bit on the coal face").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BitLaw {
    /// The depth of cut from the rock surface the cutters ahead left (a state-dependent delay),
    /// cutting and wear-flat contact, bit bounce when it is not positive.
    #[default]
    DepthOfCut,
    /// The paper's ADAMS set-up: the nominal load and torque, perturbed per pick, whatever the
    /// bit does.
    Prescribed,
    /// The quasi-static δ = 2π·v_bit/Ω: the face as a damper W₀/V.
    Rate,
}

impl BitLaw {
    pub const ALL: [BitLaw; 3] = [BitLaw::DepthOfCut, BitLaw::Prescribed, BitLaw::Rate];

    pub fn name(self) -> &'static str {
        match self {
            BitLaw::DepthOfCut => "depth_of_cut",
            BitLaw::Prescribed => "prescribed",
            BitLaw::Rate => "rate",
        }
    }

    /// The law's code on the device (`BIT_LAW_*` in shaders/types.wgsl).
    pub fn code(self) -> u32 {
        match self {
            BitLaw::DepthOfCut => 0,
            BitLaw::Prescribed => 1,
            BitLaw::Rate => 2,
        }
    }
}

/// Steel's shear modulus, which Table 1's density implies.
pub const STEEL_SHEAR_PA: f64 = 79.6e9;
/// Table 1's shear modulus as printed.
pub const PRINTED_SHEAR_PA: f64 = 7.96e9;
/// ν of the torque tube (assumed): E = 2G(1+ν).
pub const POISSON: f64 = 0.3;

/// Largest cell count: stabilizer node masks are 128 bits wide on both backends.
pub const MAX_CELLS: u32 = 128;
/// Largest number of measure points an instance observes.
pub const MAX_MEASURE_POINTS: usize = 8;
/// Largest number of picks on the bit.
pub const MAX_PICKS: u32 = 16;

impl Default for Params {
    fn default() -> Self {
        Self::paper()
    }
}

impl Params {
    /// Table 1 and §3 of the paper, with steel's shear modulus (the paper prints 7.96·10⁹ Pa
    /// beside steel's density: the mantissa of steel's 79.6 GPa) and documented assumptions for
    /// everything else.
    pub fn paper() -> Self {
        let shear = STEEL_SHEAR_PA;
        let poisson = POISSON;
        Params {
            length_m: 48.2,
            cells: 40,
            shear_modulus_pa: shear,
            polar_moment_m4: 1.884e-5,
            density_kg_m3: 7801.0,
            bit_inertia_kg_m2: 10.79,
            damping_s: 0.001,
            // E = 2G(1+ν): keeps G and the tube consistent.
            young_modulus_pa: 2.0 * shear * (1.0 + poisson),
            // A 140 mm × 117.8 mm torque tube has Table 1's polar moment.
            area_m2: 4.495e-3,
            flight_mass_kg_per_m: 30.0,
            // A solid disc of the bit's radius with Table 1's J_A: m = 2·J_A/a².
            bit_mass_kg: 2.0 * 10.79 / (0.275 * 0.275),
            bit_diameter_m: 0.55,
            rod_diameter_m: 0.45,
            drive_torsional_stiffness_n_m_per_rad: 1.0e7,
            drive_axial_stiffness_n_per_m: 1.0e9,
            face_lateral_stiffness_n_per_m: 1.0e8,
            bit_rotational_stiffness_n_m_per_rad: 0.0,
            geometric_stiffness: true,
            rotary_speed_rpm: 60.0,
            feed_speed_m_per_min: 1.0,
            // Steady start (docs/MODEL.md): a spin-up rings the 1.7 %-damped first axial mode.
            spin_up_s: 0.0,
            incline_deg: 0.0,
            gravity_m_s2: 9.81,
            hole_depth_m: None,
            hardness_f: 4.65,
            bit_law: BitLaw::DepthOfCut,
            rock_profile_bins: default_profile_bins(),
            wear_flat_length_m: WEAR_FLAT_M,
            contact_strength_ratio: 1.0,
            bit_friction_coefficient: BIT_FRICTION,
            // Calibrated on the paper's peak axial velocity at f = 4.65 (6.474 mm/s, 10 s, seed
            // 1) under the default law: 6.47 mm/s. ε = P/(π a² V) with all of P = 220 kW
            // cutting at one bit would be 1.195 σ_c (55.6 MPa): ten times the paper's vibration
            // and a bit that turns backwards (docs/MODEL.md, "How each part enters").
            specific_energy_ratio: 0.088,
            cutting_force_ratio: 0.5,
            picks: 6,
            pick_radius_outer_m: 0.26,
            pick_radius_inner_m: 0.19,
            pick_radial_force_ratio: 0.5,
            perturbation_std: 0.15,
            perturbation_correlation_s: 0.05,
            clearance_m: 0.05,
            wall_stiffness_per_hardness_n_per_m: 4.0e6,
            wall_damping_ratio: 0.1,
            wall_yield_m: 0.002,
            wall_friction: 0.3,
            axial_friction: 0.3,
            friction_regularisation_m_s: 0.01,
            implicit_friction: true,
            stabilizer_spacing_m: None,
            stabilizer_positions_m: None,
            stabilizer_oversize_m: 0.025,
            stabilizer_stiffness_n_per_m: 1.0e8,
            stabilizer_friction: 0.1,
            integrator: Integrator::Houbolt,
            duration_s: 10.0,
            dt_s: 2.0e-4,
            settle_s: 1.0,
            measure_points_m: vec![4.0, 8.0, 12.0, 16.0, 20.0],
        }
    }

    /// A preset by name.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            // `steel` names what `paper` now is.
            "paper" | "steel" => Ok(Self::paper()),
            // Table 1's printed G = 7.96·10⁹ Pa kept, for reproducing the paper literally.
            "as-printed" => {
                let mut p = Self::paper();
                p.shear_modulus_pa = PRINTED_SHEAR_PA;
                p.young_modulus_pa = 2.0 * PRINTED_SHEAR_PA * (1.0 + POISSON);
                Ok(p)
            }
            other => Err(Error::invalid(
                "preset",
                other,
                "known presets: paper, as-printed, steel",
            )),
        }
    }

    /// Sets one value by its JSON name from text (`--set key=value`).
    pub fn set(&mut self, key: &str, text: &str) -> Result<()> {
        let mut map = match serde_json::to_value(&*self) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => unreachable!("Params serialises to an object"),
        };
        let Some(slot) = map.get_mut(key) else {
            return Err(Error::invalid(key, text, "unknown parameter"));
        };
        let value: serde_json::Value = match slot {
            serde_json::Value::String(_) => serde_json::Value::String(text.to_string()),
            _ if text == "none" || text == "null" => serde_json::Value::Null,
            _ => serde_json::from_str(text)
                .map_err(|_| Error::invalid(key, text, "not a number or list"))?,
        };
        *slot = value;
        let updated: Params = serde_json::from_value(serde_json::Value::Object(map))
            .map_err(|e| Error::invalid(key, text, &e.to_string()))?;
        *self = updated;
        Ok(())
    }

    /// Every value by name, for reports.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("Params serialises")
    }

    pub fn cell_length_m(&self) -> f64 {
        self.length_m / self.cells as f64
    }
    pub fn omega_rad_s(&self) -> f64 {
        self.rotary_speed_rpm * std::f64::consts::TAU / 60.0
    }
    pub fn feed_m_s(&self) -> f64 {
        self.feed_speed_m_per_min / 60.0
    }
    pub fn bit_radius_m(&self) -> f64 {
        0.5 * self.bit_diameter_m
    }
    pub fn rod_radius_m(&self) -> f64 {
        0.5 * self.rod_diameter_m
    }
    /// σ_c = 10·f MPa (Protodyakonov).
    pub fn coal_strength_pa(&self) -> f64 {
        10.0e6 * self.hardness_f
    }
    pub fn wall_stiffness_n_per_m(&self) -> f64 {
        self.wall_stiffness_per_hardness_n_per_m * self.hardness_f
    }
    /// Mass per metre of the rod: tube plus flight.
    pub fn mass_per_m(&self) -> f64 {
        self.density_kg_m3 * self.area_m2 + self.flight_mass_kg_per_m
    }
    pub fn bending_stiffness_n_m2(&self) -> f64 {
        self.young_modulus_pa * 0.5 * self.polar_moment_m4
    }
    /// Length of rod outside the hole, from the drive end: a free span without wall (m).
    pub fn free_span_m(&self) -> f64 {
        self.hole_depth_m.map_or(0.0, |d| self.length_m - d)
    }
    pub fn steps(&self) -> u32 {
        (self.duration_s / self.dt_s).round() as u32
    }
    pub fn settle_steps(&self) -> u32 {
        (self.settle_s / self.dt_s).round() as u32
    }

    /// Checks every value; the error names the first bad field and its value.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("length_m", self.length_m),
            ("shear_modulus_pa", self.shear_modulus_pa),
            ("polar_moment_m4", self.polar_moment_m4),
            ("density_kg_m3", self.density_kg_m3),
            ("bit_inertia_kg_m2", self.bit_inertia_kg_m2),
            ("young_modulus_pa", self.young_modulus_pa),
            ("area_m2", self.area_m2),
            ("bit_mass_kg", self.bit_mass_kg),
            ("bit_diameter_m", self.bit_diameter_m),
            ("rod_diameter_m", self.rod_diameter_m),
            (
                "drive_torsional_stiffness_n_m_per_rad",
                self.drive_torsional_stiffness_n_m_per_rad,
            ),
            (
                "drive_axial_stiffness_n_per_m",
                self.drive_axial_stiffness_n_per_m,
            ),
            (
                "face_lateral_stiffness_n_per_m",
                self.face_lateral_stiffness_n_per_m,
            ),
            ("rotary_speed_rpm", self.rotary_speed_rpm),
            ("feed_speed_m_per_min", self.feed_speed_m_per_min),
            ("hardness_f", self.hardness_f),
            ("pick_radius_outer_m", self.pick_radius_outer_m),
            ("pick_radius_inner_m", self.pick_radius_inner_m),
            (
                "perturbation_correlation_s",
                self.perturbation_correlation_s,
            ),
            ("clearance_m", self.clearance_m),
            (
                "wall_stiffness_per_hardness_n_per_m",
                self.wall_stiffness_per_hardness_n_per_m,
            ),
            ("wall_yield_m", self.wall_yield_m),
            (
                "friction_regularisation_m_s",
                self.friction_regularisation_m_s,
            ),
            (
                "stabilizer_stiffness_n_per_m",
                self.stabilizer_stiffness_n_per_m,
            ),
            ("duration_s", self.duration_s),
            ("dt_s", self.dt_s),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(name, v, "must be a finite number > 0"));
            }
        }
        let non_negative = [
            ("damping_s", self.damping_s),
            ("gravity_m_s2", self.gravity_m_s2),
            ("specific_energy_ratio", self.specific_energy_ratio),
            ("flight_mass_kg_per_m", self.flight_mass_kg_per_m),
            ("spin_up_s", self.spin_up_s),
            (
                "bit_rotational_stiffness_n_m_per_rad",
                self.bit_rotational_stiffness_n_m_per_rad,
            ),
            ("cutting_force_ratio", self.cutting_force_ratio),
            ("pick_radial_force_ratio", self.pick_radial_force_ratio),
            ("perturbation_std", self.perturbation_std),
            ("wall_damping_ratio", self.wall_damping_ratio),
            ("wall_friction", self.wall_friction),
            ("axial_friction", self.axial_friction),
            ("stabilizer_oversize_m", self.stabilizer_oversize_m),
            ("stabilizer_friction", self.stabilizer_friction),
            ("settle_s", self.settle_s),
            ("wear_flat_length_m", self.wear_flat_length_m),
            ("contact_strength_ratio", self.contact_strength_ratio),
            ("bit_friction_coefficient", self.bit_friction_coefficient),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::invalid(name, v, "must be a finite number >= 0"));
            }
        }
        if !self.incline_deg.is_finite() || self.incline_deg.abs() >= 90.0 {
            return Err(Error::invalid(
                "incline_deg",
                self.incline_deg,
                "must lie in (-90, 90)",
            ));
        }
        if self.cells < 4 || self.cells > MAX_CELLS {
            return Err(Error::invalid("cells", self.cells, "must lie in 4..=128"));
        }
        if !(MIN_PROFILE_BINS..=MAX_PROFILE_BINS).contains(&self.rock_profile_bins) {
            return Err(Error::invalid(
                "rock_profile_bins",
                self.rock_profile_bins,
                &format!("must lie in {MIN_PROFILE_BINS}..={MAX_PROFILE_BINS}"),
            ));
        }
        if self.rock_profile_bins < 4 * self.picks {
            return Err(Error::invalid(
                "rock_profile_bins",
                self.rock_profile_bins,
                &format!(
                    "must be at least 4 bins per pick ({} for {} picks): a pick records its surface where the next never reads in the same step",
                    4 * self.picks,
                    self.picks
                ),
            ));
        }
        if let Some(depth) = self.hole_depth_m {
            if !(depth.is_finite() && depth > 0.0 && depth <= self.length_m) {
                return Err(Error::invalid(
                    "hole_depth_m",
                    depth,
                    &format!("must lie in (0, length_m = {} m], or none", self.length_m),
                ));
            }
        }
        if self.picks < 1 || self.picks > MAX_PICKS {
            return Err(Error::invalid("picks", self.picks, "must lie in 1..=16"));
        }
        if self.pick_radius_outer_m > self.bit_radius_m() {
            return Err(Error::invalid(
                "pick_radius_outer_m",
                self.pick_radius_outer_m,
                "must not exceed the bit radius",
            ));
        }
        if self.rod_diameter_m >= self.bit_diameter_m {
            return Err(Error::invalid(
                "rod_diameter_m",
                self.rod_diameter_m,
                "must be smaller than bit_diameter_m",
            ));
        }
        if 0.5 * self.stabilizer_oversize_m >= self.clearance_m {
            return Err(Error::invalid(
                "stabilizer_oversize_m",
                self.stabilizer_oversize_m,
                "half of it must be smaller than clearance_m",
            ));
        }
        if let Some(s) = self.stabilizer_spacing_m {
            if !(s.is_finite() && s > 0.0) {
                return Err(Error::invalid(
                    "stabilizer_spacing_m",
                    s,
                    "must be > 0 or none",
                ));
            }
        }
        if let Some(positions) = &self.stabilizer_positions_m {
            if self.stabilizer_spacing_m.is_some() {
                return Err(Error::invalid(
                    "stabilizer_positions_m",
                    format!("{positions:?}"),
                    "give either it or stabilizer_spacing_m, not both",
                ));
            }
            let dl = self.cell_length_m();
            for (k, &y) in positions.iter().enumerate() {
                if !(y.is_finite() && y > 0.0 && y < self.length_m) {
                    return Err(Error::invalid(
                        "stabilizer_positions_m",
                        y,
                        &format!("must lie on the rod, in (0, {} m)", self.length_m),
                    ));
                }
                if let Some(&prev) = k.checked_sub(1).and_then(|j| positions.get(j)) {
                    if (y / dl).floor() <= (prev / dl).floor() {
                        return Err(Error::invalid(
                            "stabilizer_positions_m",
                            y,
                            &format!(
                                "must ascend, one per cell of {dl:.3} m ({prev} m is in the same or a later cell)"
                            ),
                        ));
                    }
                }
            }
        }
        if self.dt_s >= self.duration_s {
            return Err(Error::invalid(
                "dt_s",
                self.dt_s,
                "must be smaller than duration_s",
            ));
        }
        if self.steps() > 100_000_000 {
            return Err(Error::invalid(
                "dt_s",
                self.dt_s,
                "gives more than 1e8 steps",
            ));
        }
        if self.settle_s >= self.duration_s {
            return Err(Error::invalid(
                "settle_s",
                self.settle_s,
                "must be shorter than duration_s",
            ));
        }
        if self.measure_points_m.is_empty() || self.measure_points_m.len() > MAX_MEASURE_POINTS {
            return Err(Error::invalid(
                "measure_points_m",
                format!("{:?}", self.measure_points_m),
                "needs 1 to 8 points",
            ));
        }
        let first_node = 0.5 * self.cell_length_m();
        let last_node = self.length_m - first_node;
        for &y in &self.measure_points_m {
            if !(y.is_finite() && y >= first_node && y <= last_node) {
                return Err(Error::invalid(
                    "measure_points_m",
                    y,
                    &format!("must lie inside the rod's nodes, {first_node:.3}..{last_node:.3} m"),
                ));
            }
        }
        Ok(())
    }
}
