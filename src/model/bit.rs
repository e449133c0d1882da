//! Bit–coal interaction (paper §2.3): the cutting law's nominal loads and the pick layout.
//!
//! Cutting law (Detournay–Defourny form): T_c = ½·ε·a²·δ, W_c = ζ·ε·a·δ, with ε = κ·σ_c and
//! σ_c = 10·f MPa, δ = 2π·V/Ω the nominal depth of cut per revolution. κ is calibrated so that
//! cutting at f = 4.65, 60 rev/min and 1 m/min takes the installed drive power 2 × 110 kW:
//! P = T·Ω = ½·ε·a²·(2π·V/Ω)·Ω = π·ε·a²·V, so ε = P/(π·a²·V) = 55.6 MPa = 1.195·σ_c.
//!
//! How the face answers the bit's motion is `Params::bit_law` (docs/MODEL.md, "The bit on the
//! coal face"):
//! - `depth_of_cut`: each cutter takes the depth between the bit and the surface the cutter
//!   ahead left (`model::rock_surface`), W = (W_c/δ)·Σ d_j·(1 + ξ_j) plus the wear flats'
//!   contact W_f = a·ℓ·σ and T_f = ½·μγ·a·W_f shared by the cutters in contact; a cutter with
//!   d_j ≤ 0 carries nothing (bit bounce). Its nominal loads are W_c + W_f and T_c + T_f.
//! - `prescribed`: W = s·W₀·(1 + ξ̄) and each pick's share of T₀ times (1 + ξ_j), whatever the bit
//!   does (the paper's ADAMS set-up, with the measured loads applied at the bit).
//! - `rate`: δ = 2π·v_bit/Ω, the low-frequency limit of the depth of cut (a bit at constant speed
//!   for a revolution): W = W₀·v_bit/V, the face a damper c_bit = W₀/V (integrated implicitly:
//!   explicit, it would need Δt < 2·m_A/c_bit ≈ 75 µs), T = T₀·v_bit/V; v_bit ≤ 0 is bit bounce.

use crate::model::params::{BitLaw, Params};

/// Nominal loads of one instance.
#[derive(Clone, Copy, Debug)]
pub struct CuttingLaw {
    pub specific_energy_pa: f64,
    /// δ = 2π·V/Ω, the nominal depth of cut per revolution.
    pub depth_of_cut_m: f64,
    /// The cutting part, W_c = ζ·ε·a·δ and T_c = ½·ε·a²·δ.
    pub cutting_weight_n: f64,
    pub cutting_torque_n_m: f64,
    /// The wear flats' frictional contact, W_f = a·ℓ·σ and T_f = ½·μγ·a·W_f (`depth_of_cut`
    /// only; zero under the other laws).
    pub contact_weight_n: f64,
    pub contact_torque_n_m: f64,
    /// The nominal totals: the weight on bit and the torque the steady bit carries.
    pub weight_on_bit_n: f64,
    pub torque_n_m: f64,
}

impl CuttingLaw {
    pub fn new(p: &Params) -> Self {
        let eps = p.specific_energy_ratio * p.coal_strength_pa();
        let a = p.bit_radius_m();
        let delta = std::f64::consts::TAU * p.feed_m_s() / p.omega_rad_s();
        let cutting_weight_n = p.cutting_force_ratio * eps * a * delta;
        let cutting_torque_n_m = 0.5 * eps * a * a * delta;
        let (contact_weight_n, contact_torque_n_m) = match p.bit_law {
            BitLaw::DepthOfCut => {
                let w = a * p.wear_flat_length_m * p.contact_strength_ratio * p.coal_strength_pa();
                (w, 0.5 * p.bit_friction_coefficient * a * w)
            }
            BitLaw::Prescribed | BitLaw::Rate => (0.0, 0.0),
        };
        CuttingLaw {
            specific_energy_pa: eps,
            depth_of_cut_m: delta,
            cutting_weight_n,
            cutting_torque_n_m,
            contact_weight_n,
            contact_torque_n_m,
            weight_on_bit_n: cutting_weight_n + contact_weight_n,
            torque_n_m: cutting_torque_n_m + contact_torque_n_m,
        }
    }

    /// Power T·Ω in W.
    pub fn power_w(&self, p: &Params) -> f64 {
        self.torque_n_m * p.omega_rad_s()
    }
}

/// Picks evenly spaced in angle, alternating between the outer and inner radius.
#[derive(Clone, Debug)]
pub struct PickLayout {
    pub radius_m: Vec<f64>,
    pub angle_rad: Vec<f64>,
}

impl PickLayout {
    pub fn new(p: &Params) -> Self {
        let n = p.picks as usize;
        PickLayout {
            radius_m: (0..n)
                .map(|j| {
                    if j % 2 == 0 {
                        p.pick_radius_outer_m
                    } else {
                        p.pick_radius_inner_m
                    }
                })
                .collect(),
            angle_rad: (0..n)
                .map(|j| std::f64::consts::TAU * j as f64 / n as f64)
                .collect(),
        }
    }

    /// Σ r_j: each pick carries the tangential force T/Σr_j, so the torque sums to T.
    pub fn radius_sum_m(&self) -> f64 {
        self.radius_m.iter().sum()
    }
}
