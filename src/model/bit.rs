//! Bit–coal interaction (paper §2.3): the cutting law's nominal loads and the pick layout.
//!
//! Cutting law (Detournay–Defourny form): T = ½·ε·a²·δ, W = ζ·ε·a·δ, with ε = κ·σ_c and
//! σ_c = 10·f MPa. κ is calibrated so that cutting at f = 4.65, 60 rev/min and 1 m/min takes the
//! installed drive power 2 × 110 kW: P = T·Ω = ½·ε·a²·(2π·V/Ω)·Ω = π·ε·a²·V, so
//! ε = P/(π·a²·V) = 55.6 MPa = 1.195·σ_c.
//!
//! The depth of cut per revolution is δ = 2π·v_bit/Ω: the bit's axial speed over the drive's
//! nominal rotation. Its axial part is then W = W₀·v_bit/V, the coal face acting on the bit as a
//! damper c_bit = W₀/V (integrated implicitly: explicit, it would need Δt < 2·m_A/c_bit ≈ 75 µs);
//! T = T₀·v_bit/V. The bit's own ω_bit is left out of δ because with it dT/dω = −T/ω makes the
//! soft torsional chain (Table 1's G) violently unstable, which the paper does not report. Each
//! pick j scales its share by 1 + ξ_j; δ ≤ 0 is bit bounce: no load at all.

use crate::model::params::Params;

/// Nominal loads of one instance.
#[derive(Clone, Copy, Debug)]
pub struct CuttingLaw {
    pub specific_energy_pa: f64,
    pub depth_of_cut_m: f64,
    pub weight_on_bit_n: f64,
    pub torque_n_m: f64,
}

impl CuttingLaw {
    pub fn new(p: &Params) -> Self {
        let eps = p.specific_energy_ratio * p.coal_strength_pa();
        let a = p.bit_radius_m();
        let delta = std::f64::consts::TAU * p.feed_m_s() / p.omega_rad_s();
        CuttingLaw {
            specific_energy_pa: eps,
            depth_of_cut_m: delta,
            weight_on_bit_n: p.cutting_force_ratio * eps * a * delta,
            torque_n_m: 0.5 * eps * a * a * delta,
        }
    }

    /// Cutting power T·Ω in W.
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
