//! What one instance needs on the device besides the shared rod: its loads, wall, stabilizers
//! and random key, in the `#[repr(C)]` layout that `shaders/types.wgsl` declares.

use bytemuck::{Pod, Zeroable};

use crate::model::params::{BitLaw, Params};
use crate::model::{bit, stabilizer};

/// Per-instance constants. Field order and types match `InstanceParams` in `shaders/types.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct InstanceParams {
    /// Nominal weight on bit W₀ (N): the cutting part ζ·ε·a·δ₀ and the wear flats' contact.
    pub bit_weight_n: f32,
    /// Nominal torque T₀ (N·m): the cutting part ½·ε·a²·δ₀ and the wear flats' contact.
    pub bit_torque_n_m: f32,
    /// dW/dv of the `rate` law, W₀/V: the coal face acts on the bit as this damper (N·s/m);
    /// zero under the other laws.
    pub bit_damping_n_s_per_m: f32,
    /// The wear flats' contact load W_f and torque T_f within W₀ and T₀ (`depth_of_cut`).
    pub bit_contact_weight_n: f32,
    pub bit_contact_torque_n_m: f32,
    pub wall_clearance_m: f32,
    pub wall_stiffness_n_per_m: f32,
    pub wall_damping_n_s_per_m: f32,
    pub wall_yield_m: f32,
    pub wall_friction: f32,
    pub axial_friction: f32,
    pub stabilizer_clearance_m: f32,
    pub stabilizer_stiffness_n_per_m: f32,
    pub stabilizer_damping_n_s_per_m: f32,
    pub stabilizer_friction: f32,
    pub perturbation_std: f32,
    /// exp(−knot interval / correlation time): the OU process's decay between knots.
    pub perturbation_decay: f32,
    /// Knot interval of the perturbation process, in steps.
    pub perturbation_knot_steps: u32,
    pub seed_lo: u32,
    pub seed_hi: u32,
    pub instance: u32,
    /// Bit i set: rod node i carries a stabilizer.
    pub stabilizer_mask: [u32; 4],
}

impl InstanceParams {
    pub fn new(p: &Params, seed: u64, instance: u32) -> Self {
        let node_mass = p.mass_per_m() * p.cell_length_m();
        let critical = |k: f64| 2.0 * (k * node_mass).sqrt();
        let wall_k = p.wall_stiffness_n_per_m();
        let knot_steps = perturbation_knot_steps(p);
        let law = bit::CuttingLaw::new(p);
        InstanceParams {
            bit_weight_n: law.weight_on_bit_n as f32,
            bit_torque_n_m: law.torque_n_m as f32,
            bit_damping_n_s_per_m: match p.bit_law {
                BitLaw::Rate => (law.weight_on_bit_n / p.feed_m_s()) as f32,
                BitLaw::DepthOfCut | BitLaw::Prescribed => 0.0,
            },
            bit_contact_weight_n: law.contact_weight_n as f32,
            bit_contact_torque_n_m: law.contact_torque_n_m as f32,
            wall_clearance_m: p.clearance_m as f32,
            wall_stiffness_n_per_m: wall_k as f32,
            wall_damping_n_s_per_m: (p.wall_damping_ratio * critical(wall_k)) as f32,
            wall_yield_m: p.wall_yield_m as f32,
            wall_friction: p.wall_friction as f32,
            axial_friction: p.axial_friction as f32,
            stabilizer_clearance_m: (p.clearance_m - 0.5 * p.stabilizer_oversize_m) as f32,
            stabilizer_stiffness_n_per_m: p.stabilizer_stiffness_n_per_m as f32,
            stabilizer_damping_n_s_per_m: (p.wall_damping_ratio
                * critical(p.stabilizer_stiffness_n_per_m))
                as f32,
            stabilizer_friction: p.stabilizer_friction as f32,
            perturbation_std: p.perturbation_std as f32,
            perturbation_decay: (-(knot_steps as f64 * p.dt_s) / p.perturbation_correlation_s).exp()
                as f32,
            perturbation_knot_steps: knot_steps,
            seed_lo: seed as u32,
            seed_hi: (seed >> 32) as u32,
            instance,
            stabilizer_mask: stabilizer::node_mask(p),
        }
    }

    pub fn is_stabilizer(&self, node: usize) -> bool {
        self.stabilizer_mask[node / 32] >> (node % 32) & 1 == 1
    }
}

/// The perturbation process's knot interval: a fifth of its correlation time.
pub fn knot_interval_s(p: &Params) -> f64 {
    p.perturbation_correlation_s / 5.0
}

/// Knots every `knot_interval_s`, as a whole number of steps, so that halving Δt gives the same
/// forcing (the knots do not move) when the interval is a whole number of steps.
pub fn perturbation_knot_steps(p: &Params) -> u32 {
    ((knot_interval_s(p) / p.dt_s).round() as u32).max(1)
}
