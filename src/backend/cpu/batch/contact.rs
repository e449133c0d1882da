//! Which surface each rod node meets, wall, stabilizer or nothing outside the hole
//! (`contact_surface`, the twin of step.wgsl's `contact_surface`), laid out per node and lane
//! once per batch so that the contact pass reads unit-stride rows instead of branching per lane.

use crate::model::instance::InstanceParams;
use crate::real::Real;
use crate::setup::tables::Tables;

/// What a rod node's contact meets: the wall, or the stabilizer fitted there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    pub clearance_m: f32,
    pub stiffness_n_per_m: f32,
    pub damping_n_s_per_m: f32,
    pub friction: f32,
    pub axial_friction: f32,
    /// The radius at which the contact's friction acts (flight or stabilizer), in the
    /// tables' precision.
    pub radius_m: f64,
}

/// What a node outside the hole meets: nothing. The clearance is the largest f32, so the
/// gap never closes (e = r − c stays far below any penetration, and 0·e is 0, not NaN), and
/// the stiffness, damping and friction are 0 besides.
pub const NO_WALL_CLEARANCE_M: f32 = f32::MAX;

/// The surface rod node `node` of instance `ip` meets (WGSL `contact_surface`): none for the
/// nodes outside the hole (`node < outside_nodes`), else the stabilizer fitted there or the wall.
pub fn contact_surface(
    ip: &InstanceParams,
    node: usize,
    outside_nodes: usize,
    rod_radius: f64,
    stabilizer_radius: f64,
) -> Surface {
    if node < outside_nodes {
        Surface {
            clearance_m: NO_WALL_CLEARANCE_M,
            stiffness_n_per_m: 0.0,
            damping_n_s_per_m: 0.0,
            friction: 0.0,
            axial_friction: 0.0,
            radius_m: rod_radius,
        }
    } else if ip.is_stabilizer(node) {
        Surface {
            clearance_m: ip.stabilizer_clearance_m,
            stiffness_n_per_m: ip.stabilizer_stiffness_n_per_m,
            damping_n_s_per_m: ip.stabilizer_damping_n_s_per_m,
            friction: ip.stabilizer_friction,
            axial_friction: ip.stabilizer_friction,
            radius_m: stabilizer_radius,
        }
    } else {
        Surface {
            clearance_m: ip.wall_clearance_m,
            stiffness_n_per_m: ip.wall_stiffness_n_per_m,
            damping_n_s_per_m: ip.wall_damping_n_s_per_m,
            friction: ip.wall_friction,
            axial_friction: ip.axial_friction,
            radius_m: rod_radius,
        }
    }
}

/// Per node and lane, what the contact pass reads (see `Batch::contact`).
pub(super) struct ContactRows<R> {
    pub clearance: Vec<R>,
    pub stiffness: Vec<R>,
    pub damping: Vec<R>,
    pub friction: Vec<R>,
    pub axial_friction: Vec<R>,
    pub radius: Vec<R>,
    pub yield_m: Vec<R>,
}

impl<R: Real> ContactRows<R> {
    pub fn new(tables: &Tables<R>, params: &[InstanceParams]) -> Self {
        let lanes = params.len();
        let len = tables.cells * lanes;
        let mut rows = ContactRows {
            clearance: Vec::with_capacity(len),
            stiffness: Vec::with_capacity(len),
            damping: Vec::with_capacity(len),
            friction: Vec::with_capacity(len),
            axial_friction: Vec::with_capacity(len),
            radius: Vec::with_capacity(len),
            yield_m: params
                .iter()
                .map(|ip| R::of(ip.wall_yield_m as f64))
                .collect(),
        };
        let (rod, stabilizer) = (tables.rod_radius.f64(), tables.stabilizer_radius.f64());
        let f = |v: f32| R::of(v as f64);
        for i in 0..tables.cells {
            for ip in params {
                let surface = contact_surface(ip, i, tables.outside_nodes, rod, stabilizer);
                rows.clearance.push(f(surface.clearance_m));
                rows.stiffness.push(f(surface.stiffness_n_per_m));
                rows.damping.push(f(surface.damping_n_s_per_m));
                rows.friction.push(f(surface.friction));
                rows.axial_friction.push(f(surface.axial_friction));
                rows.radius.push(R::of(surface.radius_m));
            }
        }
        rows
    }
}
