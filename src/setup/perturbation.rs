//! The pick-load perturbation's process: an Ornstein–Uhlenbeck process per pick, sampled at
//! knots from the instance's own generator stream (the WGSL step draws the same words).

use crate::model::instance::InstanceParams;
use crate::rng;

/// The normal draw for pick `j` at knot `knot` of one instance.
pub fn knot_normal(ip: &InstanceParams, j: usize, knot: u32) -> f32 {
    let seed = ip.seed_lo as u64 | (ip.seed_hi as u64) << 32;
    let w = rng::block(seed, ip.instance, rng::stream::PICK_BASE + j as u32, knot);
    rng::normal_f32(w[0], w[1])
}

/// One exact Ornstein–Uhlenbeck step between knots, in f32 as on the device.
pub fn ou_step(ip: &InstanceParams, prev: f32, normal: f32) -> f32 {
    let a = ip.perturbation_decay;
    a * prev + (1.0 - a * a).sqrt() * ip.perturbation_std * normal
}
