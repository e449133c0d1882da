//! The lateral wall friction's stiff slope, taken implicitly: the twin of step.wgsl's
//! `lateral_friction_correction`.
//!
//! Near rolling (slip speed under the regularisation v_reg) the friction's slope μ·N/v_reg in the
//! tangential speed is stiff: 0.3 × 25 kN / 0.01 m/s on a 78 kg node is a time scale of 1e-4 s,
//! under the paper's step. Taken from the predicted state alone, it fed whirl bursts that a step
//! four times smaller did not have. The chains take their slopes in their pivots; the lateral
//! planes share one factored matrix, so their slope enters after the solve instead: the
//! linearised implicit force F = Fₚ − c·(v − vₚ), solved with the node's own response to the
//! change, gives ΔF = −c/(1 + c·β·A⁻¹(w, w))·(v¹ − vₚ) (v¹ the solved slip speed, with the
//! torsion's solved spin); the increments then take A⁻¹·ΔF, a second right-hand side of the
//! planes' factor. Each node's change is found from its own response only: its neighbours'
//! (at most 5.5·10⁻³ of it at the paper's step, where the mass dominates A; tests/
//! lateral_friction.rs) act in the next step.

use super::Batch;
use crate::integrate::scheme::Integrator;
use crate::integrate::system::{add_increment, Scheme};
use crate::real::Real;

/// The friction's stiffness ratio β·c·A⁻¹(w, w) (its slope against the node's own effective
/// stiffness) above which a node takes the implicit correction. Below it the correction would
/// move the node by under 10⁻⁴ of its slip increment's departure from the predicted, which the
/// explicit force already resolves (at the paper's step, β = 11/(6Δt) and A⁻¹(w, w) ≈ 2.5·10⁻¹⁰
/// m/N: a node sliding at the rod's surface speed, 1.4 m/s, on 1 kN sits near 2·10⁻⁸, one
/// rolling under 25 kN near 2).
pub const STIFF_SLOPE: f64 = 1e-4;

impl<R: Real> Batch<'_, R> {
    /// Corrects the lateral planes' new state by the friction's implicit slope.
    pub(super) fn lateral_friction_correction(&mut self, scheme: Scheme<R>) {
        if self.any_stiff {
            crate::simd::widest(
                #[inline(always)]
                || self.correct_lateral(scheme),
            );
        }
    }

    /// `lateral_friction_correction`'s work, inlined into the widest vector unit's copy.
    #[inline(always)]
    fn correct_lateral(&mut self, scheme: Scheme<R>) {
        let t = self.tables;
        let lanes = self.lanes;
        let [nx, nz, gain, slip_pred] = &self.lateral_slope;
        // This step's increments: the newest slot of Houbolt's (rotated) history, else the rows
        // the solves wrote.
        let houbolt = t.integrator == Integrator::Houbolt;
        let [kept_x, kept_z] = &self.lateral_increments;
        let (inc_x, inc_z, inc_t) = if houbolt {
            (
                &self.lateral_x.h[1],
                &self.lateral_z.h[1],
                &self.torsion.h[1],
            )
        } else {
            (kept_x, kept_z, &self.torsion_increments)
        };
        let radius = &self.contact.radius;
        let [fx, fz] = &mut self.lateral_correction;
        for j in 0..t.cells {
            let row = j * lanes..(j + 1) * lanes;
            let w = 2 * j * lanes..(2 * j + 1) * lanes;
            let (nx, nz, gain) = (&nx[row.clone()], &nz[row.clone()], &gain[row.clone()]);
            let (slip_pred, radius, inc_t) = (
                &slip_pred[row.clone()],
                &radius[row.clone()],
                &inc_t[row.clone()],
            );
            let (inc_x, inc_z) = (&inc_x[w.clone()], &inc_z[w]);
            let (fx, fz) = (&mut fx[row.clone()], &mut fz[row]);
            for l in 0..lanes {
                let slip = inc_x[l] * nz[l] - inc_z[l] * nx[l] + radius[l] * inc_t[l];
                // Where the gain is 0 the other rows may be stale: none of them is used.
                let (x, z) = if gain[l] > R::zero() {
                    let change = -gain[l] * (slip - slip_pred[l]);
                    (change * nz[l], -change * nx[l])
                } else {
                    (R::zero(), R::zero())
                };
                fx[l] = x;
                fz[l] = z;
            }
        }
        // The correction's force rows (x then z; the rotations' and the bit's stay zero), solved
        // with the planes' shared factor as a second right-hand side.
        let rows = 2 * t.nodes * lanes;
        let correction = &mut self.pivoted[..rows];
        for (plane, force) in [(&mut self.lateral_x, &*fx), (&mut self.lateral_z, &*fz)] {
            correction.fill(R::zero());
            for j in 0..t.cells {
                correction[2 * j * lanes..(2 * j + 1) * lanes]
                    .copy_from_slice(&force[j * lanes..(j + 1) * lanes]);
            }
            t.lateral.factor.solve_lanes(correction, lanes);
            for i in 0..2 * t.nodes {
                add_increment(
                    plane,
                    i,
                    lanes,
                    &correction[i * lanes..(i + 1) * lanes],
                    scheme,
                );
            }
        }
    }
}
