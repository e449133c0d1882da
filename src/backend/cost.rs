//! Floating-point operations per instance-step, counted from the step's code (batch.rs and its
//! WGSL twin), so that throughput converts to GFLOP/s. Adds, multiplies, divisions, square roots
//! and sin/cos each count one; min, max and comparisons count none. Contact is counted as if
//! every node touched the wall (the rod mostly rests on it) and the bit as cutting.

use crate::integrate::scheme::Integrator;
use crate::model::params::BitLaw;
use crate::setup::Tables;

/// Per-step operation counts of the step's phases.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StepCost {
    pub base_forces: u64,
    pub contact: u64,
    pub bit: u64,
    /// The axial load's geometric stiffness (0 where it is off).
    pub geometric: u64,
    pub integrate: u64,
    pub observe: u64,
}

impl StepCost {
    pub fn of<R>(t: &Tables<R>) -> Self {
        let nodes = t.nodes as u64;
        let cells = t.cells as u64;
        let picks = t.pick_radius.len() as u64;
        let points = t.measure.len() as u64;
        let predict = match t.integrator {
            Integrator::Houbolt => 7,
            Integrator::Newmark => 8,
        };
        // Two forces (6 each), two predictions, two predicted speeds (5 each).
        let base_forces = nodes * (12 + 2 * predict + 10);
        // Two predictions, z, the static reaction, the radius (4), the gap; in contact: normal
        // (2 div, 3 ė, 3 force), slip (5), its inverse norm (7), two frictions (6), four force
        // updates (11), the rod's friction and normal sums (2).
        let contact = cells * (2 * predict + 1 + 1 + 4 + 1 + 2 + 3 + 3 + 5 + 7 + 6 + 11 + 2);
        // The implicit friction's two slopes: the inverse norm cubed (2), its scale (2), the
        // torsion's (6) and the axial's (4).
        let implicit = t.implicit_friction;
        // And the node's stiffness test: the torsion's slope in the slip (2), the summed
        // compliance (3) and the largest slope against it (4) (the correction after the solves,
        // which runs only where a node's slope is stiff, is not counted: see
        // friction_correction.rs).
        let contact = contact + if implicit { cells * (14 + 9) } else { 0 };
        // Constants (about 20), per pick: interpolation 3, tangential 3, torque 2, sum 1,
        // rotation 6, radial 1, lateral 4.
        // `depth_of_cut` adds the bit's position and helix offset (6), its turn and angle (8),
        // and per pick its spot (6), the two bins' depths and their interpolation (11), the
        // load (4) and the crossing test (3).
        let bit = 20
            + 2 * predict
            + picks * 20
            + match t.bit_law {
                BitLaw::DepthOfCut => predict + 14 + picks * 24,
                BitLaw::Prescribed | BitLaw::Rate => 0,
            };
        // Per element: two axial displacement predictions (3 each) and the compression (4);
        // per plane four predictions, four shape additions, the difference, the three entries
        // (4, 5, 5) and the four row updates (7).
        let geometric = if t.geometric {
            nodes * (2 * 3 + 4 + 2 * (4 * 3 + 4 + 1 + 14 + 7))
        } else {
            0
        };
        // Per DOF of a system with half-bandwidth b: right-hand side 10, K·x 3(1+2b), LDLᵀ solve
        // 4b+1, update 6.
        let system = |dofs: u64, b: u64| dofs * (10 + 3 * (1 + 2 * b) + 4 * b + 1 + 6);
        let bw = |s: &crate::integrate::effective::SystemTables<R>| s.factor.bandwidth as u64;
        // A chain's per-lane pivots, per DOF: Δₚ and e·Δₚ (4), the pivot (1 + 1 + 2), its
        // reciprocal (1), the backward sweep's l (1); the substitutions as the shared factor's.
        let lane_pivots = if implicit { 2 * nodes * 10 } else { 0 };
        let integrate = system(nodes, bw(&t.torsion))
            + system(nodes, bw(&t.axial))
            + 2 * system(2 * nodes, bw(&t.lateral))
            + lane_pivots;
        // Per point: two interpolations (6), radius (4), Welford (5), axial speed (9), misc (4);
        // per cell: the radius anywhere (4); the bit speed and its statistics (about 12); the
        // friction and normal means (6).
        // Kahan's compensation: three more per compensated sum (two per point, eight at the bit).
        let observe = points * 28 + cells * 4 + 18 + 3 * (2 * points + 8);
        StepCost {
            base_forces,
            contact,
            bit,
            geometric,
            integrate,
            observe,
        }
    }

    pub fn total(&self) -> u64 {
        self.base_forces + self.contact + self.bit + self.geometric + self.integrate + self.observe
    }
}
