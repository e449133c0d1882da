//! The static equilibrium each run starts from: the rod resting in the hole under gravity.
//!
//! Gravity acts in the vertical (z) plane only, so x stays 0 and the z plane is solved with the
//! wall as a one-sided spring at every rod node, by active-set iteration: free (inside the
//! clearance), elastic (penetration up to ΔM: force k·e) or yielded (force capped at k·ΔM).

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

/// The z-plane static deflection (all lateral DOFs) of one instance, in m and rad.
pub fn lateral_equilibrium(p: &Params, rod: &RodMatrices, inst: &InstanceParams) -> Vec<f64> {
    let (gravity, _) = gravity_loads(p, rod);
    let cells = rod.nodes - 1;
    let mut states = vec![WallState::Free; cells];
    let mut z: Vec<f64> = vec![0.0; 2 * rod.nodes];
    // Elastic states settle first; only then may a node yield (a free first iterate sags
    // metres past the wall, and classifying that as yielded would not converge).
    let mut allow_yield = false;
    for _ in 0..200 {
        let mut k = rod.lateral.stiffness.clone();
        let mut f = gravity.clone();
        for (i, state) in states.iter().enumerate() {
            let (clr, kw, _, _) = wall_of(inst, i);
            let side = z[2 * i].signum();
            match state {
                WallState::Free => {}
                WallState::Elastic => {
                    k.add(2 * i, 2 * i, kw);
                    f[2 * i] += side * kw * clr;
                }
                WallState::Yielded => f[2 * i] -= side * kw * inst.wall_yield_m as f64,
            }
        }
        z = k
            .factor()
            .expect("lateral stiffness with wall springs is positive definite")
            .solve_one(&f);
        let next: Vec<WallState> = (0..cells)
            .map(|i| {
                let (clr, _, _, _) = wall_of(inst, i);
                let e = z[2 * i].abs() - clr;
                if e <= 0.0 {
                    WallState::Free
                } else if !allow_yield || e <= inst.wall_yield_m as f64 {
                    WallState::Elastic
                } else {
                    WallState::Yielded
                }
            })
            .collect();
        if next == states {
            if allow_yield {
                break;
            }
            allow_yield = true;
        }
        states = next;
    }
    z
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

/// The wall's static reaction (z component) on rod node `node` at static deflection `z`.
pub fn wall_reaction(inst: &InstanceParams, node: usize, z: f64) -> f64 {
    let (clr, kw, _, _) = wall_of(inst, node);
    let e = z.abs() - clr;
    if e <= 0.0 {
        0.0
    } else {
        -z.signum() * kw * e.min(inst.wall_yield_m as f64)
    }
}
