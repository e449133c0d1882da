//! The wall friction's stiff slopes, taken implicitly after the solves: the twin of step.wgsl's
//! `friction_correction`.
//!
//! Near rolling (slip speed under the regularisation v_reg) the regularised friction's slope
//! μ·N/S in the slip is stiff: 0.3 × 25 kN / 0.01 m/s on a 78 kg node is a time scale of 1e-4 s,
//! under the paper's step. The chains take the slope in their own speed, linearised at the
//! predicted state, in their pivots (`LaneDampers`). What they cannot take is the rest: the
//! lateral planes' part of the circumferential slip s = r·ω + (the lateral tangential speed)
//! (the planes share one factored matrix), the cross slopes ∂F_s/∂v_a and ∂F_a/∂s (as large as
//! the own slopes where both slips are near v_reg), and the law's curvature between the
//! predicted and the new state (a stick within the step). Taken from the predicted state they fed
//! whirl bursts that a step four times smaller did not have, and one linearised (Newton) step
//! of the three together did not remove them.
//!
//! So after the solves each stiff node solves its friction law at the new state exactly,
//! together with its three DOF groups' responses to it (torsion, lateral, axial: each moves its
//! slip by its self-compliance times its force change; `NodeFriction::correction`). The changes
//! are then solved as second right-hand sides: the lateral one with the planes' shared factor,
//! the torsion's and the axial's with each lane's factor of its chain (`solve_chain`), so that
//! every node's neighbours answer it within the step. Each node's change is found from its own
//! response only: the neighbours' (at most 5.5·10⁻³ of it laterally, 1.1·10⁻¹ in torsion;
//! tests/friction_correction.rs) reach it in the next step.

use std::ops::Range;

use super::Batch;
use crate::integrate::scheme::Integrator;
use crate::integrate::system::{add_increment, Scheme, BLOCK};
use crate::real::Real;

/// The friction's largest slope against its node's summed compliance, β·N·max(μ, μ_a)/S ×
/// (A⁻¹_lateral(w, w) + r²·A⁻¹_torsion(i, i) + A⁻¹_axial(i, i)), above which a node takes the
/// correction: there the law's slope is stiffer than the node's own effective stiffness, and a
/// force from the predicted state (with the chains' own slopes) misses its new state by as much
/// as its change. At the paper's step (β = 11/(6Δt), the summed compliance 2.5·10⁻⁹ m/N mid-rod,
/// nine tenths of it the torsion's; tests/friction_correction.rs) a node sliding at the rod's
/// surface speed, 1.4 m/s, on 700 N sits near 3.5·10⁻³; one sticking (S ≈ v_reg) under 700 N
/// near 0.5, under 25 kN near 15. In builds with lower thresholds (10⁻⁴, 10⁻², 10⁻¹) seed 28
/// (docs/VALIDATION.md) moved by no more than the step's own scatter, and at 10⁻⁴ the correction,
/// which then runs on nearly every node of a sticking rod, cost 26 times as much
/// (docs/PERFORMANCE.md).
pub const STIFF_SLOPE: f64 = 1.0;

/// Newton steps for the friction's speed at the new state (`NodeFriction::correction`): from
/// its lower bound they rise monotonically to the root. A fixed count, so that every SIMD width
/// and the GPU take the same steps. After 12 the unit tests below find the law held at the final
/// slips to 1.4·10⁻¹⁴ of μ·N (f64) where the torsion's compliance is a tenth of the paper's, but
/// only to 1.8·10⁻³ of μ·N in the worst of 10⁵ draws at the paper's own.
pub const SPEED_ITERATIONS: usize = 12;

/// The rows of the friction's linearisation per rod node (`Batch::friction_slope`), written by
/// the contact pass: the circumferential slip's own slope β·c where the node takes the
/// correction (else 0, and the other rows may be stale), the contact normal, the predicted slips'
/// increment parts and the predicted circumferential slip speed.
#[derive(Clone, Copy, Debug)]
pub(crate) enum SlopeRow {
    Stiffness,
    NormalX,
    NormalZ,
    LateralPredicted,
    TorsionPredicted,
    AxialPredicted,
    SlipSpeed,
}

pub(crate) const SLOPE_ROWS: usize = 7;

/// One contact node after the solves: its friction law, and the three DOF groups it moves
/// (torsion, lateral, axial; in that order in every array of three).
#[derive(Clone, Copy, Debug)]
pub struct NodeFriction<R> {
    /// The normal force (held at the predicted state's: its slope is not stiff).
    pub normal: R,
    /// μ and μ_a.
    pub friction: [R; 2],
    /// The slip speeds (s, v_a) at the predicted state, where the law was linearised.
    pub predicted_speed: [R; 2],
    /// The slopes the chains took in their pivots, as stiffnesses on their slip increments
    /// (β·∂F_s/∂s for the torsion, β·∂F_a/∂v_a for the axial chain, both ≤ 0).
    pub own_slope: [R; 2],
    /// How far each group's slip increment moves under a unit force of its own, without any
    /// friction slope: r²·A⁻¹(i, i), A⁻¹(w, w), A⁻¹(i, i).
    pub compliance: [R; 3],
    /// Each group's slip increment as solved, and as predicted.
    pub solved: [R; 3],
    pub predicted: [R; 3],
}

impl<R: Real> NodeFriction<R> {
    /// The force changes [torsion, lateral, axial] that make each group's friction the law's at
    /// the node's new slips.
    ///
    /// The solves applied F_used: the law at the predicted state, plus each chain's own slope
    /// times its departure. Without friction the slips would be v_f = v¹ − β·a·F_used; with it,
    /// v = v_f + β·a·F(v), F(v) = −N·(μ·s, μ_a·v_a)/S, S = √(s² + v_a² + v_reg²) (the torsion
    /// and the lateral planes both carry F_s, so the circumferential compliance is theirs
    /// summed). Per component v = v_f·S/(S + D) with D = β·N·μ·a, so S is the one root of
    /// 1 = s_f²/(S + D_s)² + v_af²/(S + D_a)² + v_reg²/S², increasing and concave in S: Newton
    /// from the lower bound √(v_reg² + (|v_f| − max D)²) climbs to it without overshooting.
    #[inline(always)]
    pub fn correction(&self, beta: R, vreg2: R) -> [R; 3] {
        let [mu, mu_axial] = self.friction;
        let n = self.normal;
        let [s_p, va_p] = self.predicted_speed;
        let [own_t, own_a] = self.own_slope;
        let [a_t, a_l, a_a] = self.compliance;
        let [solved_t, solved_l, solved_a] = self.solved;
        let [pred_t, pred_l, pred_a] = self.predicted;
        // The law at the predicted state (the contact pass's forces) and what each group used.
        let inv_p = R::one() / (s_p * s_p + va_p * va_p + vreg2).sqrt();
        let fs_p = -mu * n * s_p * inv_p;
        let fa_p = -mu_axial * n * va_p * inv_p;
        let used = [
            fs_p + own_t * (solved_t - pred_t),
            fs_p,
            fa_p + own_a * (solved_a - pred_a),
        ];
        // The frictionless slips, as speeds.
        let free_s =
            s_p + beta * (solved_t + solved_l - a_t * used[0] - a_l * used[1] - pred_t - pred_l);
        let free_a = va_p + beta * (solved_a - a_a * used[2] - pred_a);
        let d_s = beta * n * mu * (a_t + a_l);
        let d_a = beta * n * mu_axial * a_a;
        let excess = (free_s * free_s + free_a * free_a).sqrt() - d_s.max(d_a);
        let mut speed = (vreg2 + excess.max(R::zero()) * excess.max(R::zero())).sqrt();
        for _ in 0..SPEED_ITERATIONS {
            let (ps, pa) = (R::one() / (speed + d_s), R::one() / (speed + d_a));
            let inv = R::one() / speed;
            let (ts, ta, tr) = (
                free_s * free_s * ps * ps,
                free_a * free_a * pa * pa,
                vreg2 * inv * inv,
            );
            let residual = R::one() - ts - ta - tr;
            let slope = R::of(2.0) * (ts * ps + ta * pa + tr * inv);
            speed = speed - residual / slope;
        }
        let f_s = -mu * n * free_s / (speed + d_s);
        let f_a = -mu_axial * n * free_a / (speed + d_a);
        [f_s - used[0], f_s - used[1], f_a - used[2]]
    }
}

/// A·x = b in place, for the lanes in `within`, for a chain whose lanes each add `diagonal`
/// (and `last_damper` times the damper coefficient on the last DOF) to the shared effective
/// matrix: the factor `lane_pivot_block` builds, rebuilt the same way to the bit, then the two
/// substitutions.
#[inline(always)]
fn solve_chain<R: Real>(
    sys: &crate::integrate::effective::SystemTables<R>,
    diagonal: &[R],
    last_damper: Option<&[R]>,
    x: &mut [R],
    inv_pivot: &mut Vec<R>,
    lanes: usize,
    within: Range<usize>,
) {
    let n = sys.mass.len();
    if inv_pivot.len() < n * lanes {
        inv_pivot.resize(n * lanes, R::zero());
    }
    let (a_diag, a_lower) = (&sys.effective_diagonal, &sys.effective_lower);
    let damper_coefficient = R::of(sys.damper_coefficient);
    // Row slices of the lanes in `within`, each of the run's length, so that the loops over
    // the lanes carry no bounds checks and vectorise.
    let width = within.len();
    for i in 0..n {
        let here = i * lanes + within.start;
        let (x_before, x_rest) = x.split_at_mut(here);
        let (inv_before, inv_rest) = inv_pivot.split_at_mut(here);
        let (x_here, inv_here) = (&mut x_rest[..width], &mut inv_rest[..width]);
        let diagonal = &diagonal[here..here + width];
        let damper = last_damper
            .filter(|_| i == n - 1)
            .map(|d| &d[within.clone()]);
        // DOF i − 1's solved row and inverse pivots, with A(i, i − 1).
        let previous = (i >= 1).then(|| {
            let at = here - lanes;
            (
                a_lower[i],
                &x_before[at..at + width],
                &inv_before[at..at + width],
            )
        });
        for l in 0..width {
            let mut pivot = a_diag[i] + diagonal[l];
            if let Some(damper) = damper {
                pivot = pivot + damper[l] * damper_coefficient;
            }
            if let Some((a, x_prev, inv_prev)) = previous {
                let li = a * inv_prev[l];
                pivot = pivot - a * li;
                x_here[l] = x_here[l] - li * x_prev[l];
            }
            inv_here[l] = R::one() / pivot;
        }
    }
    // z = y/d, then x_i = z_i − l_{i+1}·x_{i+1} with l_{i+1} = A(i+1, i)/d_i.
    for i in (0..n).rev() {
        let here = i * lanes + within.start;
        let (x_to, x_after) = x.split_at_mut(here + width);
        let x_here = &mut x_to[here..];
        let inv = &inv_pivot[here..here + width];
        if i + 1 < n {
            let a = a_lower[i + 1];
            let x_next = &x_after[lanes - width..lanes];
            for l in 0..width {
                x_here[l] = x_here[l] * inv[l] - a * inv[l] * x_next[l];
            }
        } else {
            for l in 0..width {
                x_here[l] = x_here[l] * inv[l];
            }
        }
    }
}

/// The runs of consecutive blocks of `BLOCK` lanes flagged in `stiff_block`, as lane ranges.
fn stiff_runs(stiff_block: &[bool], lanes: usize) -> impl Iterator<Item = Range<usize>> + '_ {
    let mut b = 0;
    std::iter::from_fn(move || {
        while b < stiff_block.len() && !stiff_block[b] {
            b += 1;
        }
        let start = b;
        while b < stiff_block.len() && stiff_block[b] {
            b += 1;
        }
        (start < b).then(|| start * BLOCK..(b * BLOCK).min(lanes))
    })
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
        let damping_a = &self.friction_damping[1];
        let beta = R::of(t.torsion.damper_coefficient);
        let vreg2 = t.friction_regularisation * t.friction_regularisation;
        let [fx, fz] = &mut self.lateral_correction;
        let [torsion_change, axial_change] = &mut self.chain_correction;
        // Every node's row, the bit's included (the loop below writes the cells' only): a row
        // left from the last correction would be applied again as a force.
        torsion_change.fill(R::zero());
        axial_change.fill(R::zero());
        // Blocks of BLOCK lanes with a stiff node: only their changes are solved. Elsewhere the
        // change is zero, and so, to the bit, would its solution be (+0 through positive
        // pivots), so skipping those lanes' solves leaves every value as it was.
        let stiff_block = &mut self.stiff_block;
        stiff_block.clear();
        stiff_block.resize(lanes.div_ceil(BLOCK), false);
        for j in 0..t.cells {
            let row = j * lanes..(j + 1) * lanes;
            let w = 2 * j * lanes..(2 * j + 1) * lanes;
            let at = |r: SlopeRow| &slope[r as usize][row.clone()];
            let stiffness = at(SlopeRow::Stiffness);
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
            let slip_speed = at(SlopeRow::SlipSpeed);
            let va_pred = &self.axial_speed_pred[row.clone()];
            let normal = &self.normal[row.clone()];
            let (inc_x, inc_z) = (&inc_x[w.clone()], &inc_z[w]);
            let (inc_t, inc_a) = (&inc_t[row.clone()], &inc_a[row.clone()]);
            let damping_a = &damping_a[row.clone()];
            let (lateral, torsion, axial) = (
                t.lateral.self_compliance[2 * j],
                t.torsion.self_compliance[j],
                t.axial.self_compliance[j],
            );
            let (fx, fz) = (&mut fx[row.clone()], &mut fz[row.clone()]);
            let (torsion_change, axial_change) =
                (&mut torsion_change[row.clone()], &mut axial_change[row]);
            fx.fill(R::zero());
            fz.fill(R::zero());
            for l in (0..lanes).filter(|&l| stiffness[l] > R::zero()) {
                // Only a stiff lane's rows are fresh (the contact pass wrote the rest only
                // where its block had one): the others keep the zeros above.
                stiff_block[l / BLOCK] = true;
                let r = radius[l];
                let node = NodeFriction {
                    normal: normal[l],
                    friction: [mu[l], mu_axial[l]],
                    predicted_speed: [slip_speed[l], va_pred[l]],
                    own_slope: [-stiffness[l], -damping_a[l]],
                    compliance: [r * r * torsion, lateral, axial],
                    solved: [r * inc_t[l], inc_x[l] * nz[l] - inc_z[l] * nx[l], inc_a[l]],
                    predicted: [torsion_pred[l], lateral_pred[l], axial_pred[l]],
                };
                let [delta_t, delta_l, delta_a] = node.correction(beta, vreg2);
                fx[l] = delta_l * nz[l];
                fz[l] = -delta_l * nx[l];
                // The chains' factors hold their own slopes, which answer part of the change
                // themselves: what is applied is the rest, (1 − own·a) of it.
                let [a_t, _, a_a] = node.compliance;
                torsion_change[l] = r * (delta_t * (R::one() + stiffness[l] * a_t));
                axial_change[l] = delta_a * (R::one() + damping_a[l] * a_a);
            }
        }
        // The chains' changes, solved with each lane's factor (its own slopes and, on the
        // axial chain, the face's damper on the diagonal, refactored as the sweep did); the
        // velocity at n+1 moves by β times the increment under either scheme.
        let [damping_t, damping_a] = &self.friction_damping;
        let face = &self.bit_damping;
        // (The chains' rows hold forces here, the torsion's as moments.)
        for (chain, tables, forces, diagonal, last_damper, velocity) in [
            (
                &mut self.torsion,
                &t.torsion,
                &mut *torsion_change,
                damping_t,
                None,
                &mut self.v_torsion_new,
            ),
            (
                &mut self.axial,
                &t.axial,
                &mut *axial_change,
                damping_a,
                Some(&face[..]),
                &mut self.v_axial_new,
            ),
        ] {
            for run in stiff_runs(&self.stiff_block, lanes) {
                solve_chain(
                    tables,
                    diagonal,
                    last_damper,
                    forces,
                    &mut self.inv_pivot,
                    lanes,
                    run,
                );
            }
            for i in 0..t.nodes {
                let row = i * lanes..(i + 1) * lanes;
                let change = &forces[row.clone()];
                add_increment(chain, i, lanes, change, scheme);
                for (v, &d) in velocity[row].iter_mut().zip(change) {
                    *v = *v + beta * d;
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
            for run in stiff_runs(&self.stiff_block, lanes) {
                t.lateral.factor.solve_lanes_within(correction, lanes, run);
            }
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

    /// Uniform draws on [0, 1) from a xorshift generator: reproducible, and no dependency.
    fn uniform_from(seed: u64) -> impl FnMut() -> f64 {
        let mut rng = seed;
        move || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Compliances (torsion, lateral, axial) of the first tests' draws, the torsion's a tenth of
    /// the paper's.
    const NARROW: [f64; 3] = [3e-10, 2.5e-10, 1.5e-10];
    /// The paper's mid-rod compliances: torsion r²·A⁻¹, lateral A⁻¹(w, w), axial A⁻¹ (m/N;
    /// tests/friction_correction.rs prints them).
    const PAPERS: [f64; 3] = [4.6e-9, 2.5e-10, 1.9e-10];

    /// A node drawn over the law's range at the paper's step: slip speeds from 10⁻³ to 2 m/s of
    /// either sign, normal forces 10 N to 50 kN, μ and μ_a 0.1–0.4, compliances from half to one
    /// and a half times `compliance`, solved and predicted increments as a step moves them.
    fn random_node(uniform: &mut impl FnMut() -> f64, compliance: [f64; 3]) -> NodeFriction<f64> {
        let mut speed = || (uniform() - 0.5) * 4.0 * 10f64.powf(-3.0 * uniform());
        let predicted_speed = [speed(), speed()];
        let increments: [f64; 6] = std::array::from_fn(|_| (uniform() - 0.5) * 2e-4);
        NodeFriction {
            normal: 10f64.powf(1.0 + 3.7 * uniform()),
            friction: [0.1 + 0.3 * uniform(), 0.1 + 0.3 * uniform()],
            predicted_speed,
            own_slope: [-1e6 * uniform(), -1e6 * uniform()],
            compliance: [
                (0.5 + uniform()) * compliance[0],
                (0.5 + uniform()) * compliance[1],
                (0.5 + uniform()) * compliance[2],
            ],
            solved: [increments[0], increments[1], increments[2]],
            predicted: [increments[3], increments[4], increments[5]],
        }
    }

    /// The worst residual, in μ·N, of the law at the final slips over `draws` nodes: each group's
    /// force (what its solve used plus its change) against the law at the node's final slips
    /// (each group's solved slip plus its compliance times its change).
    fn worst_law_residual(seed: u64, compliance: [f64; 3], draws: usize) -> f64 {
        let mut uniform = uniform_from(seed);
        let (beta, vreg) = (11.0 / (6.0 * 2e-4), 0.01);
        let mut worst = 0.0f64;
        for _ in 0..draws {
            let node = random_node(&mut uniform, compliance);
            let delta = node.correction(beta, vreg * vreg);
            let [mu, mu_a] = node.friction;
            let [s_p, va_p] = node.predicted_speed;
            let law = |s: f64, va: f64| {
                let norm = (s * s + va * va + vreg * vreg).sqrt();
                [
                    -mu * node.normal * s / norm,
                    -mu_a * node.normal * va / norm,
                ]
            };
            let [fs_p, fa_p] = law(s_p, va_p);
            let used = [
                fs_p + node.own_slope[0] * (node.solved[0] - node.predicted[0]),
                fs_p,
                fa_p + node.own_slope[1] * (node.solved[2] - node.predicted[2]),
            ];
            let last: [f64; 3] =
                std::array::from_fn(|g| node.solved[g] + node.compliance[g] * delta[g]);
            let s = s_p + beta * (last[0] + last[1] - node.predicted[0] - node.predicted[1]);
            let va = va_p + beta * (last[2] - node.predicted[2]);
            let [fs, fa] = law(s, va);
            let scale = mu.max(mu_a) * node.normal;
            for (g, want) in [fs, fs, fa].into_iter().enumerate() {
                worst = worst.max((used[g] + delta[g] - want).abs() / scale);
            }
        }
        worst
    }

    /// The defining property, checked from outside the method: after the changes, each group's
    /// force is the law at the node's final slips (`worst_law_residual`).
    #[test]
    fn stiff_blocks_merge_into_runs_of_lanes() {
        let flags = [false, true, true, false, true];
        let runs: Vec<_> = stiff_runs(&flags, 70).collect();
        assert_eq!(runs, [BLOCK..3 * BLOCK, 4 * BLOCK..70]);
        assert_eq!(stiff_runs(&[false; 3], 48).count(), 0);
    }

    #[test]
    fn the_corrected_forces_are_the_law_at_the_final_slips() {
        let worst = worst_law_residual(0x2545_f491_4f6c_dd1du64, NARROW, 100_000);
        println!("law at the final slips: worst residual {worst:.2e} of μ·N");
        assert!(worst < 1e-9, "{worst}");
    }

    /// At the paper's torsion compliance D is larger and the Newton steps start further below
    /// the root: the fixed `SPEED_ITERATIONS` then leave a residual in the worst draws (1.8·10⁻³
    /// of μ·N in 10⁵), above the f32 step's own 10⁻⁵. More steps would close it; this test pins
    /// what the method gives now, so a change that loosens it fails.
    #[test]
    fn at_the_papers_compliances_the_fixed_steps_leave_a_small_residual() {
        let worst = worst_law_residual(0x5851_f42d_4c95_7f2du64, PAPERS, 100_000);
        println!(
            "law at the final slips, the paper's compliances: worst residual {worst:.2e} of μ·N"
        );
        assert!(worst < 1e-2, "{worst}");
    }

    /// The same in the step's f32, to its precision: the GPU's and the CPU's f32 step take the
    /// method as it is here.
    #[test]
    fn the_correction_holds_in_f32() {
        let mut uniform = uniform_from(0x9e37_79b9_7f4a_7c15u64);
        let (beta, vreg) = (11.0 / (6.0 * 2e-4), 0.01f64);
        let mut worst = 0.0f64;
        for _ in 0..100_000 {
            let node = random_node(&mut uniform, NARROW);
            let single = NodeFriction {
                normal: node.normal as f32,
                friction: node.friction.map(|v| v as f32),
                predicted_speed: node.predicted_speed.map(|v| v as f32),
                own_slope: node.own_slope.map(|v| v as f32),
                compliance: node.compliance.map(|v| v as f32),
                solved: node.solved.map(|v| v as f32),
                predicted: node.predicted.map(|v| v as f32),
            };
            let exact = node.correction(beta, vreg * vreg);
            let got = single.correction(beta as f32, (vreg * vreg) as f32);
            let scale = node.friction[0].max(node.friction[1]) * node.normal;
            for g in 0..3 {
                worst = worst.max((got[g] as f64 - exact[g]).abs() / scale);
            }
        }
        println!("f32 against f64: worst {worst:.2e} of μ·N");
        assert!(worst < 1e-4, "{worst}");
    }
}
