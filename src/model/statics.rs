//! The static equilibrium each run starts from: the rod resting in the hole under gravity.
//!
//! Gravity acts in the vertical (z) plane; the hole's centreline (`HoleShape`) may curve in both.
//! The wall is a one-sided radial spring about the centreline at every rod node, solved by
//! active-set iteration: free (inside the clearance), elastic (penetration up to ΔM: force k·e)
//! or yielded (force capped at k·ΔM). The nodes outside a hole shorter than the rod
//! (`Params::hole_depth_m`) meet no wall: they hang free from the chuck to the hole's mouth.

use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::model::params::Params;
use crate::model::rod::RodMatrices;

/// Gravity per node: (lateral z component on w DOFs, axial component), both in N.
pub fn gravity_loads(p: &Params, rod: &RodMatrices) -> (Vec<f64>, Vec<f64>) {
    let beta = p.incline_deg.to_radians();
    let g = p.gravity_m_s2;
    let lateral: Vec<f64> = (0..2 * rod.nodes)
        .map(|d| {
            if d % 2 == 0 {
                -rod.lateral.mass[d] * g * beta.cos()
            } else {
                0.0
            }
        })
        .collect();
    let axial = rod.axial.mass.iter().map(|m| -m * g * beta.sin()).collect();
    (lateral, axial)
}

#[derive(Clone, Copy, PartialEq)]
enum WallState {
    Free,
    Elastic,
    Yielded,
}

/// The static deflection of one instance in its hole: every lateral DOF (w, ψ per node) of the
/// x and z planes, in m and rad from the straight design line.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    /// Rod nodes 0..this stand outside the hole (`hole::nodes_outside`): no wall holds them.
    pub outside: usize,
}

/// Node i's offset from the hole's centre and its distance, (dx, dz, r). A node on the z axis
/// of a straight hole gets r = |dz| exactly, as the one-plane solve had.
fn offset(x: &[f64], z: &[f64], hole: &HoleShape, i: usize) -> (f64, f64, f64) {
    let (cx, cz) = hole.at(i);
    let (dx, dz) = (x[2 * i] - cx, z[2 * i] - cz);
    let r = if dx == 0.0 { dz.abs() } else { dx.hypot(dz) };
    (dx, dz, r)
}

/// The unit vector from the hole's centre to the node (0 for a centred node).
fn outward(dx: f64, dz: f64, r: f64) -> (f64, f64) {
    if r > 0.0 {
        (dx / r, dz / r)
    } else {
        (0.0, 0.0)
    }
}

/// The static equilibrium of one instance in `hole` (gravity along −z, the face holding the bit
/// at the hole's centre): the wall as a one-sided radial spring about the centreline at every
/// rod node, by active-set iteration over the wall states, with each contact's direction taken
/// from the previous iterate. With the direction fixed the two planes decouple and share one
/// matrix; a straight hole leaves x at 0 and reduces to the z-plane solve.
pub fn lateral_equilibrium(
    p: &Params,
    rod: &RodMatrices,
    inst: &InstanceParams,
    hole: &HoleShape,
) -> Equilibrium {
    let (gravity, _) = gravity_loads(p, rod);
    let cells = rod.nodes - 1;
    let dofs = 2 * rod.nodes;
    let bit = 2 * cells;
    let outside = crate::model::hole::nodes_outside(p, &rod.node_y);
    let mut states = vec![WallState::Free; cells];
    let (mut x, mut z) = (vec![0.0; dofs], vec![0.0; dofs]);
    // The directions the states were formed with: a converged solve has the same states and
    // directions twice.
    let mut directions = vec![(0.0, 0.0); cells];
    // Elastic states settle first; only then may a node yield (a free first iterate sags
    // metres past the wall, and classifying that as yielded would not converge).
    let mut allow_yield = false;
    for _ in 0..200 {
        let mut k = rod.lateral.stiffness.clone();
        let (mut fx, mut fz) = (vec![0.0; dofs], gravity.clone());
        let (bx, bz) = hole.at(rod.nodes - 1);
        let face = p.face_lateral_stiffness_n_per_m;
        fx[bit] += face * bx;
        fz[bit] += face * bz;
        for (i, state) in states.iter().enumerate() {
            let (clr, kw, _, _) = wall_of(inst, i);
            let (nx, nz) = directions[i];
            let (cx, cz) = hole.at(i);
            match state {
                WallState::Free => {}
                WallState::Elastic => {
                    k.add(2 * i, 2 * i, kw);
                    fx[2 * i] += nx * kw * clr + kw * cx;
                    fz[2 * i] += nz * kw * clr + kw * cz;
                }
                WallState::Yielded => {
                    let cap = inst.wall_yield_m as f64;
                    fx[2 * i] -= nx * kw * cap;
                    fz[2 * i] -= nz * kw * cap;
                }
            }
        }
        let factor = k
            .factor()
            .expect("lateral stiffness with wall springs is positive definite");
        // A straight hole loads no x (gravity is in z): its x plane stays at 0 unsolved.
        x = if fx.iter().all(|&f| f == 0.0) {
            vec![0.0; dofs]
        } else {
            factor.solve_one(&fx)
        };
        z = factor.solve_one(&fz);
        let mut next_directions = directions.clone();
        let next: Vec<WallState> = (0..cells)
            .map(|i| {
                let (clr, _, _, _) = wall_of(inst, i);
                let (dx, dz, r) = offset(&x, &z, hole, i);
                next_directions[i] = outward(dx, dz, r);
                let e = r - clr;
                if i < outside || e <= 0.0 {
                    WallState::Free
                } else if !allow_yield || e <= inst.wall_yield_m as f64 {
                    WallState::Elastic
                } else {
                    WallState::Yielded
                }
            })
            .collect();
        // Only a contact's direction matters (a free node's may flip as it passes the centre).
        let turned = (0..cells).any(|i| {
            let (a, b) = (directions[i], next_directions[i]);
            next[i] != WallState::Free && (a.0 - b.0).abs() + (a.1 - b.1).abs() > 1e-12
        });
        if next == states && !turned {
            if allow_yield {
                break;
            }
            allow_yield = true;
        }
        states = next;
        directions = next_directions;
    }
    Equilibrium { x, z, outside }
}

/// Clearance, stiffness, damping and friction of node i's contact (wall or stabilizer), in f64.
pub fn wall_of(inst: &InstanceParams, node: usize) -> (f64, f64, f64, f64) {
    if inst.is_stabilizer(node) {
        (
            inst.stabilizer_clearance_m as f64,
            inst.stabilizer_stiffness_n_per_m as f64,
            inst.stabilizer_damping_n_s_per_m as f64,
            inst.stabilizer_friction as f64,
        )
    } else {
        (
            inst.wall_clearance_m as f64,
            inst.wall_stiffness_n_per_m as f64,
            inst.wall_damping_n_s_per_m as f64,
            inst.wall_friction as f64,
        )
    }
}

/// The axial static deflection under the axial part of gravity (no friction at rest).
pub fn axial_equilibrium(p: &Params, rod: &RodMatrices) -> Vec<f64> {
    let (_, axial) = gravity_loads(p, rod);
    rod.axial
        .stiffness
        .factor()
        .expect("axial stiffness is positive definite")
        .solve_one(&axial)
}

/// The wall's static reaction (x, z) on rod node `node` of the equilibrium `eq` in `hole`.
pub fn wall_reaction(
    inst: &InstanceParams,
    node: usize,
    eq: &Equilibrium,
    hole: &HoleShape,
) -> (f64, f64) {
    let (clr, kw, _, _) = wall_of(inst, node);
    let (dx, dz, r) = offset(&eq.x, &eq.z, hole, node);
    let e = r - clr;
    if node < eq.outside || e <= 0.0 {
        (0.0, 0.0)
    } else {
        let (nx, nz) = outward(dx, dz, r);
        let e = e.min(inst.wall_yield_m as f64);
        (-nx * kw * e, -nz * kw * e)
    }
}
