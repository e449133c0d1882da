//! The wall friction's stiff slopes, taken implicitly after the solves: the twin of step.wgsl's
//! `friction_correction`.
//!
//! Near rolling (slip speed under the regularisation v_reg) the regularised friction's slope
//! μ·N/S in the slip is stiff: 0.3 × 25 kN / 0.01 m/s on a 78 kg node is a time scale of 1e-4 s,
//! under the paper's step. The chains take the slope in their own speed in their pivots
//! (`LaneDampers`). What they cannot take is the rest of the 2×2 slope of the friction in the
//! slip (circumferential s = r·ω + the lateral tangential speed, axial v_a): the lateral planes'
//! part of s (they share one factored matrix) and the cross slopes ∂F_s/∂v_a, ∂F_a/∂s, as large
//! as the own slopes where both slips are near v_reg. Taken from the predicted state, they fed
//! whirl bursts that a step four times smaller did not have.
//!
//! So after the solves each stiff node solves its linearised friction law F = Fₚ + K·(σ − σₚ)
//! (σ the slips' increment parts, K = β·∂F/∂v) together with its three DOF groups' own
//! responses (torsion, lateral, axial: each moves its slip by its compliance times the force
//! change), a 3×3 per node (`node_correction`). The lateral change is solved with the planes'
//! shared factor as a second right-hand side; the torsion's and the axial's move their node
//! only, because their neighbours' response is at most 1.2·10⁻² of the node's own at the paper's
//! step, where the mass dominates the effective matrix (tests/friction_correction.rs). Each
//! node's change is found from its own response only: its neighbours' (at most 5.5·10⁻³ of it
//! laterally) act in the next step.

use super::Batch;
use crate::integrate::scheme::Integrator;
use crate::integrate::system::{add_increment, Scheme};
use crate::real::Real;

/// The friction's largest slope against its node's summed compliance, β·N·max(μ, μ_a)/S ×
/// (A⁻¹_lateral(w, w) + r²·A⁻¹_torsion(i, i) + A⁻¹_axial(i, i)), above which a node takes the
/// correction. Below it the correction would move the node by under 10⁻⁴ of its slip
/// increment's departure from the predicted, which the explicit force already resolves (at the
/// paper's step, β = 11/(6Δt) and the summed compliance ≈ 7·10⁻¹⁰ m/N: a node sliding at the
/// rod's surface speed, 1.4 m/s, on 1 kN sits near 5·10⁻⁸, one rolling under 25 kN near 5).
pub const STIFF_SLOPE: f64 = 1e-4;

/// The rows of the friction's linearisation per rod node (`Batch::friction_slope`), written by
/// the contact pass: the circumferential slip's own slope β·c where the node takes the
/// correction (else 0, and the other rows may be stale), the cross slope's β·N·s·v_a/S³ (times μ
/// or μ_a), the contact normal, and the predicted slips' increment parts.
#[derive(Clone, Copy, Debug)]
pub(crate) enum SlopeRow {
    Stiffness,
    Cross,
    NormalX,
    NormalZ,
    LateralPredicted,
    TorsionPredicted,
    AxialPredicted,
}

pub(crate) const SLOPE_ROWS: usize = 7;

/// One contact node's linearised friction and the responses of the DOF groups it moves.
#[derive(Clone, Copy, Debug)]
pub struct NodeSlopes<R> {
    /// K_ss = β·∂F_s/∂s ≤ 0: the circumferential force's slope in its own slip.
    pub circumferential: R,
    /// K_sa = β·∂F_s/∂v_a and K_as = β·∂F_a/∂s: the cross slopes.
    pub circumferential_by_axial: R,
    pub axial_by_circumferential: R,
    /// How far each group's slip increment moves under a unit force of its own (torsion
    /// r²·A⁻¹(i, i) and axial A⁻¹(i, i), each with its own slope in its pivot; lateral
    /// A⁻¹(w, w)).
    pub compliance: [R; 3],
}

/// The force changes [torsion, lateral, axial] that make a node's friction consistent with its
/// final slips, from the solved slips' departures e = [torsion, lateral, axial] from the
/// predicted.
///
/// The torsion took F_s's slope in its own part of s, the axial chain F_a's in v_a, the lateral
/// planes nothing; with σ* = σ¹ + a·δ per group, the three conditions
///   δ_t = K_ss·(σ_l* − σ_lₚ) + K_sa·(σ_a* − σ_aₚ)
///   δ_l = K_ss·(σ_t* + σ_l* − σₚ) + K_sa·(σ_a* − σ_aₚ)
///   δ_a = K_as·(σ_t* + σ_l* − σₚ)
/// give δ_l = (1 + K_ss·a_t)·δ_t + K_ss·e_t and δ_a in terms of δ_t, and one division for δ_t.
#[inline(always)]
pub fn node_correction<R: Real>(k: &NodeSlopes<R>, e: [R; 3]) -> [R; 3] {
    let [a_t, a_l, a_a] = k.compliance;
    let [e_t, e_l, e_a] = e;
    let k_ss = k.circumferential;
    let (k_sa, k_as) = (k.circumferential_by_axial, k.axial_by_circumferential);
    let p = R::one() + k_ss * a_t;
    let q = k_ss * e_t;
    let g = k_sa * k_as * a_a;
    let lateral_base = e_l + a_l * q;
    let axial_base = e_t + lateral_base;
    let axial_gain = a_t + a_l * p;
    let den = R::one() - k_ss * a_l * p - g * axial_gain;
    let delta_t = (k_ss * lateral_base + k_sa * e_a + g * axial_base) / den;
    let delta_l = p * delta_t + q;
    let delta_a = k_as * (axial_base + axial_gain * delta_t);
    [delta_t, delta_l, delta_a]
}

impl<R: Real> Batch<'_, R> {
    /// Corrects the new state by the friction's implicit slopes at the stiff nodes.
    pub(super) fn friction_correction(&mut self, scheme: Scheme<R>) {
        if self.any_stiff {
            crate::simd::widest(
                #[inline(always)]
                || self.correct(scheme),
            );
        }
    }

    /// `friction_correction`'s work, inlined into the widest vector unit's copy.
    #[inline(always)]
    fn correct(&mut self, scheme: Scheme<R>) {
        let t = self.tables;
        let lanes = self.lanes;
        let slope = &self.friction_slope;
        // This step's increments: the newest slot of Houbolt's (rotated) history, else the rows
        // the solves wrote.
        let houbolt = t.integrator == Integrator::Houbolt;
        let [kept_x, kept_z] = &self.lateral_increments;
        let (inc_x, inc_z, inc_t, inc_a) = if houbolt {
            (
                &self.lateral_x.h[1],
                &self.lateral_z.h[1],
                &self.torsion.h[1],
                &self.axial.h[1],
            )
        } else {
            (
                kept_x,
                kept_z,
                &self.torsion_increments,
                &self.axial_increments,
            )
        };
        let c = &self.contact;
        let [damping_t, damping_a] = &self.friction_damping;
        let [fx, fz] = &mut self.lateral_correction;
        let [torsion_change, axial_change] = &mut self.chain_correction;
        for j in 0..t.cells {
            let row = j * lanes..(j + 1) * lanes;
            let w = 2 * j * lanes..(2 * j + 1) * lanes;
            let at = |r: SlopeRow| &slope[r as usize][row.clone()];
            let (stiffness, cross) = (at(SlopeRow::Stiffness), at(SlopeRow::Cross));
            let (nx, nz) = (at(SlopeRow::NormalX), at(SlopeRow::NormalZ));
            let (lateral_pred, torsion_pred, axial_pred) = (
                at(SlopeRow::LateralPredicted),
                at(SlopeRow::TorsionPredicted),
                at(SlopeRow::AxialPredicted),
            );
            let (mu, mu_axial, radius) = (
                &c.friction[row.clone()],
                &c.axial_friction[row.clone()],
                &c.radius[row.clone()],
            );
            let (inc_x, inc_z) = (&inc_x[w.clone()], &inc_z[w]);
            let (inc_t, inc_a) = (&inc_t[row.clone()], &inc_a[row.clone()]);
            let (damping_t, damping_a) = (&damping_t[row.clone()], &damping_a[row.clone()]);
            let (lateral, torsion, axial) = (
                t.lateral.self_compliance[2 * j],
                t.torsion.self_compliance[j],
                t.axial.self_compliance[j],
            );
            let (fx, fz) = (&mut fx[row.clone()], &mut fz[row.clone()]);
            let (torsion_change, axial_change) =
                (&mut torsion_change[row.clone()], &mut axial_change[row]);
            for l in 0..lanes {
                // Where the stiffness is 0 the other rows may be stale: none of them is used.
                let (x, z, dq_t, dq_a) = if stiffness[l] > R::zero() {
                    // The chains' compliances with their own slopes in their pivots.
                    let c_t = torsion / (R::one() + damping_t[l] * torsion);
                    let c_a = axial / (R::one() + damping_a[l] * axial);
                    let r = radius[l];
                    let slopes = NodeSlopes {
                        circumferential: -stiffness[l],
                        circumferential_by_axial: mu[l] * cross[l],
                        axial_by_circumferential: mu_axial[l] * cross[l],
                        compliance: [r * r * c_t, lateral, c_a],
                    };
                    let departures = [
                        r * inc_t[l] - torsion_pred[l],
                        inc_x[l] * nz[l] - inc_z[l] * nx[l] - lateral_pred[l],
                        inc_a[l] - axial_pred[l],
                    ];
                    let [delta_t, delta_l, delta_a] = node_correction(&slopes, departures);
                    (
                        delta_l * nz[l],
                        -delta_l * nx[l],
                        c_t * (r * delta_t),
                        c_a * delta_a,
                    )
                } else {
                    (R::zero(), R::zero(), R::zero(), R::zero())
                };
                fx[l] = x;
                fz[l] = z;
                torsion_change[l] = dq_t;
                axial_change[l] = dq_a;
            }
        }
        // The chains' changes move their node only (see the module's comment), and its velocity
        // at n+1 by β times as much under either scheme.
        let beta = R::of(t.torsion.damper_coefficient);
        for (chain, change, velocity) in [
            (&mut self.torsion, &*torsion_change, &mut self.v_torsion_new),
            (&mut self.axial, &*axial_change, &mut self.v_axial_new),
        ] {
            for j in 0..t.cells {
                let row = j * lanes..(j + 1) * lanes;
                let change = &change[row.clone()];
                if slope[SlopeRow::Stiffness as usize][row.clone()]
                    .iter()
                    .any(|&k| k > R::zero())
                {
                    add_increment(chain, j, lanes, change, scheme);
                    for (v, &d) in velocity[row].iter_mut().zip(change) {
                        *v = *v + beta * d;
                    }
                }
            }
        }
        // The lateral correction's force rows (x then z; the rotations' and the bit's stay
        // zero), solved with the planes' shared factor as a second right-hand side.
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The 3×3 of `node_correction`'s conditions, written out as a matrix and solved by Gaussian
    /// elimination with partial pivoting in f64: an independent reference for the substitution.
    fn by_elimination(k: &NodeSlopes<f64>, e: [f64; 3]) -> [f64; 3] {
        let [a_t, a_l, a_a] = k.compliance;
        let [e_t, e_l, e_a] = e;
        let (k_ss, k_sa, k_as) = (
            k.circumferential,
            k.circumferential_by_axial,
            k.axial_by_circumferential,
        );
        // Unknowns (δ_t, δ_l, δ_a); each row is a condition minus its right-hand side.
        let mut m = [
            [1.0, -k_ss * a_l, -k_sa * a_a, k_ss * e_l + k_sa * e_a],
            [
                -k_ss * a_t,
                1.0 - k_ss * a_l,
                -k_sa * a_a,
                k_ss * (e_t + e_l) + k_sa * e_a,
            ],
            [-k_as * a_t, -k_as * a_l, 1.0, k_as * (e_t + e_l)],
        ];
        for col in 0..3 {
            let pivot = (col..3)
                .max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))
                .unwrap();
            m.swap(col, pivot);
            for row in col + 1..3 {
                let f = m[row][col] / m[col][col];
                for k in col..4 {
                    m[row][k] -= f * m[col][k];
                }
            }
        }
        let mut x = [0.0; 3];
        for row in (0..3).rev() {
            let s: f64 = (row + 1..3).map(|k| m[row][k] * x[k]).sum();
            x[row] = (m[row][3] - s) / m[row][row];
        }
        x
    }

    /// Over the friction law's own range (both slips from 0 to 100 v_reg, either sign; normal
    /// forces 10 N to 50 kN; the paper's compliances), the substitution matches the elimination,
    /// and the corrected forces obey the linearised law at the corrected slips.
    #[test]
    fn node_correction_solves_the_three_conditions() {
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut uniform = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (beta, vreg) = (11.0 / (6.0 * 2e-4), 0.01);
        let mut worst = 0.0f64;
        for _ in 0..10_000 {
            let s = (uniform() - 0.5) * 200.0 * vreg;
            let va = (uniform() - 0.5) * 200.0 * vreg;
            let normal = 10f64.powf(1.0 + 3.7 * uniform());
            let (mu, mu_a) = (0.1 + 0.3 * uniform(), 0.1 + 0.3 * uniform());
            let s3 = (s * s + va * va + vreg * vreg).powf(1.5);
            let slopes = NodeSlopes {
                circumferential: -beta * mu * normal * (va * va + vreg * vreg) / s3,
                circumferential_by_axial: beta * mu * normal * s * va / s3,
                axial_by_circumferential: beta * mu_a * normal * s * va / s3,
                compliance: [
                    (0.5 + uniform()) * 3e-10,
                    (0.5 + uniform()) * 2.5e-10,
                    (0.5 + uniform()) * 1.5e-10,
                ],
            };
            let e = [
                (uniform() - 0.5) * 1e-5,
                (uniform() - 0.5) * 1e-5,
                (uniform() - 0.5) * 1e-5,
            ];
            let got = node_correction(&slopes, e);
            let want = by_elimination(&slopes, e);
            let scale = want.iter().fold(1e-30f64, |m, v| m.max(v.abs()));
            for (g, w) in got.iter().zip(want) {
                worst = worst.max((g - w).abs() / scale);
            }
            // The law at the corrected slips: the lateral planes (which took nothing) carry the
            // whole circumferential change, the axial chain its cross part.
            let [a_t, a_l, a_a] = slopes.compliance;
            let s_change = e[0] + a_t * got[0] + e[1] + a_l * got[1];
            let a_change = e[2] + a_a * got[2];
            let law = slopes.circumferential * s_change + slopes.circumferential_by_axial * a_change;
            assert!((got[1] - law).abs() <= 1e-9 * scale.max(law.abs()));
        }
        println!("node_correction against elimination: worst relative difference {worst:.2e}");
        assert!(worst < 1e-9, "{worst}");
    }
}
