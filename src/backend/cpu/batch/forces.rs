//! The force passes of the step, the twins of step.wgsl's `node_forces` (which runs the base and
//! contact passes as one loop) and `bit_forces`. Each pass is a loop over rod nodes that hands
//! one node's rows of every lane to a branch-free row function (`base_row`, `contact_row`); the
//! row function copies a block of lanes of every input row into local arrays, computes, and
//! writes the block back (`by_tiers`), so that the loop over a block's lanes vectorises with no
//! aliasing question left for the compiler, in the widest vector unit the CPU has.

use super::friction_correction::{SlopeRow, SLOPE_ROWS, STIFF_SLOPE};
use super::{r, Batch};
use crate::integrate::scheme::Integrator;
use crate::integrate::system::{history_row, predict_values, predicted_increment, tiers, BLOCK};
use crate::real::Real;
use crate::setup::tables::DriveState;
use crate::simd::{chosen_width, Width};

impl<R: Real> Batch<'_, R> {
    /// Gravity, the nominal motion's inertia and the quasi-static split's correction terms.
    pub(super) fn base_forces(&mut self, d: &DriveState) {
        let t = self.tables;
        let lanes = self.lanes;
        let n = t.nodes;
        let (s, s_dot, s_ddot) = (r::<R>(d.s), r::<R>(d.s_dot), r::<R>(d.s_ddot));
        let (integ, dt) = (t.integrator, t.dt);
        let bit = n - 1;
        let t0s = &self.bit_torque[..lanes];
        let w0s = &self.bit_weight[..lanes];
        for i in 0..n {
            let row = i * lanes..(i + 1) * lanes;
            let inputs = BaseInputs {
                jt: t.torsion.mass[i],
                ma: t.axial.mass[i],
                gt: t.torsion_green[i],
                ga: t.axial_green[i],
                torsion: history_row(&self.torsion, i, lanes),
                axial: history_row(&self.axial, i, lanes),
                t0s,
                w0s,
                at_bit: i == bit,
                drive: [s, s_dot, s_ddot],
                omega: t.omega,
                feed: t.feed,
                damping: t.damping,
                integ,
                dt,
            };
            base_row(
                &inputs,
                &mut self.f_torsion[row.clone()],
                &mut self.f_axial[row.clone()],
                &mut self.omega_pred[row.clone()],
                &mut self.axial_speed_pred[row],
            );
        }
        // The contact pass writes the cells' lateral w rows; the bit's only gets the bit's load
        // (and the geometric stiffness's).
        let bit_row = 2 * bit * lanes..(2 * bit + 1) * lanes;
        self.f_x[bit_row.clone()].fill(R::zero());
        self.f_z[bit_row].fill(R::zero());
    }

    /// The dynamic gap element at every rod node: normal force with yield, regularised Coulomb
    /// friction around the circumference (lateral force and torque) and along the axis.
    ///
    /// Branch-free over lanes so that it vectorises: a node off the wall gets a zero normal
    /// force, which zeroes every force term (the same sums as skipping them), and the normal
    /// direction is taken of max(r, tiny) so that a centred rod gives 0, not NaN.
    pub(super) fn contact_forces(&mut self) {
        let t = self.tables;
        let lanes = self.lanes;
        let vreg2 = t.friction_regularisation * t.friction_regularisation;
        let tiny = R::min_positive_value();
        let c = &self.contact;
        let (integ, dt) = (t.integrator, t.dt);
        // The scheme's damper coefficient (the same for both chains) where the slope is implicit.
        let implicit = t
            .implicit_friction
            .then(|| R::of(t.torsion.damper_coefficient));
        // -f32::MAX as in the WGSL, not -∞: the same start on both sides.
        self.worst_penetration.fill(-R::max_value());
        self.any_stiff = false;
        for i in 0..t.cells {
            let w = 2 * i;
            let row = i * lanes..(i + 1) * lanes;
            let wrow = w * lanes..(w + 1) * lanes;
            let [damping_t, damping_a] = &mut self.friction_damping;
            let (xa, xb, xc) = history_row(&self.lateral_x, w, lanes);
            let (za, zb, zc) = history_row(&self.lateral_z, w, lanes);
            let (ta, tb, tc) = history_row(&self.torsion, i, lanes);
            let (aa, ab, ac) = history_row(&self.axial, i, lanes);
            let inputs = ContactInputs {
                x: [xa, xb, xc],
                z: [za, zb, zc],
                torsion: [ta, tb, tc],
                axial: [aa, ab, ac],
                x_static: &self.static_offset_x[row.clone()],
                z_static: &self.static_lateral[wrow.clone()],
                reaction_x: &self.static_reaction_x[row.clone()],
                reaction: &self.static_reaction[row.clone()],
                clearance: &c.clearance[row.clone()],
                stiffness: &c.stiffness[row.clone()],
                damping: &c.damping[row.clone()],
                friction: &c.friction[row.clone()],
                axial_friction: &c.axial_friction[row.clone()],
                radius: &c.radius[row.clone()],
                yields: &c.yield_m[..lanes],
                omega: &self.omega_pred[row.clone()],
                speed: &self.axial_speed_pred[row.clone()],
                integ,
                dt,
                vreg2,
                tiny,
                implicit,
                compliance: if implicit.is_some() {
                    [
                        t.lateral.self_compliance[2 * i],
                        t.torsion.self_compliance[i],
                        t.axial.self_compliance[i],
                    ]
                } else {
                    [R::zero(); 3]
                },
            };
            contact_row(
                &inputs,
                &mut self.f_x[wrow.clone()],
                &mut self.f_z[wrow.clone()],
                &mut self.f_torsion[row.clone()],
                &mut self.f_axial[row.clone()],
                &mut self.normal[row.clone()],
                &mut self.axial_friction[row.clone()],
                [&mut damping_t[row.clone()], &mut damping_a[row.clone()]],
                self.friction_slope.each_mut().map(|r| &mut r[row.clone()]),
                &mut self.any_stiff,
                &mut self.worst_penetration,
            );
        }
    }
}

/// One node's row of what `base_forces` reads, all lanes.
struct BaseInputs<'a, R> {
    jt: R,
    ma: R,
    gt: R,
    ga: R,
    torsion: (&'a [R], &'a [R], &'a [R]),
    axial: (&'a [R], &'a [R], &'a [R]),
    t0s: &'a [R],
    w0s: &'a [R],
    at_bit: bool,
    /// s, ṡ, s̈.
    drive: [R; 3],
    omega: R,
    feed: R,
    damping: R,
    integ: Integrator,
    dt: R,
}

/// `base_forces` on one node's row.
fn base_row<R: Real>(
    c: &BaseInputs<R>,
    f_t: &mut [R],
    f_a: &mut [R],
    omega_pred: &mut [R],
    speed_pred: &mut [R],
) {
    let lanes = f_t.len();
    let mut kernel = BaseKernel {
        c,
        out: [f_t, f_a, omega_pred, speed_pred],
    };
    by_tiers(lanes, c.integ, &mut kernel);
}

/// The base forces on lanes l0..l0 + W, into [f_t, f_a, omega_pred, speed_pred].
#[inline(always)]
fn base_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &BaseInputs<R>,
    l0: usize,
    out: &mut [&mut [R]; 4],
) {
    let integ = block_integrator::<HOUBOLT>();
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let [s, s_dot, s_ddot] = c.drive;
    let (jt, ma, gt, ga) = (c.jt, c.ma, c.gt, c.ga);
    let (ta, tb, tc) = (get(c.torsion.0), get(c.torsion.1), get(c.torsion.2));
    let (aa, ab, ac) = (get(c.axial.0), get(c.axial.1), get(c.axial.2));
    let (t0s, w0s) = (get(c.t0s), get(c.w0s));
    // One loop per output, each over the lanes alone: in one loop the compiler paired the
    // torsion's and the axial's operations into 2-wide vectors and left the lanes scalar.
    let mut res = [[R::zero(); W]; 4];
    let bit_load = s + s_dot * c.damping;
    for l in 0..W {
        let mut ft = -jt * c.omega * s_dot + s_ddot * t0s[l] * jt * gt;
        if c.at_bit {
            ft = ft + bit_load * t0s[l];
        }
        res[0][l] = ft;
    }
    for l in 0..W {
        let mut fa = -ma * c.feed * s_dot + s_ddot * w0s[l] * ma * ga;
        if c.at_bit {
            fa = fa + bit_load * w0s[l];
        }
        res[1][l] = fa;
    }
    // Physical speeds at the predicted state, for friction and the bit law.
    for l in 0..W {
        let (_, qt) = predict_values(ta[l], tb[l], tc[l], integ, c.dt);
        res[2][l] = s * c.omega - s_dot * t0s[l] * gt + qt;
    }
    for l in 0..W {
        let (_, qa) = predict_values(aa[l], ab[l], ac[l], integ, c.dt);
        res[3][l] = s * c.feed - s_dot * w0s[l] * ga + qa;
    }
    for (row, v) in out.iter_mut().zip(&res) {
        row[l0..l0 + W].copy_from_slice(v);
    }
}

/// One node's row of everything the contact pass reads, all lanes.
struct ContactInputs<'a, R> {
    /// The lateral x and z history rows of the node's w DOF.
    x: [&'a [R]; 3],
    z: [&'a [R]; 3],
    torsion: [&'a [R]; 3],
    axial: [&'a [R]; 3],
    /// The node's static offset from the hole's centre (x, z) and the wall's static reaction.
    x_static: &'a [R],
    z_static: &'a [R],
    reaction_x: &'a [R],
    reaction: &'a [R],
    clearance: &'a [R],
    stiffness: &'a [R],
    damping: &'a [R],
    friction: &'a [R],
    axial_friction: &'a [R],
    radius: &'a [R],
    yields: &'a [R],
    omega: &'a [R],
    speed: &'a [R],
    integ: Integrator,
    dt: R,
    vreg2: R,
    tiny: R,
    /// The scheme's damper coefficient where the friction's slope is implicit.
    implicit: Option<R>,
    /// The node's self-compliances (`SystemTables::self_compliance`) where implicit: lateral
    /// A⁻¹(w, w), torsional, axial.
    compliance: [R; 3],
}

/// The gap element on one node's row, every lane.
#[allow(clippy::too_many_arguments)]
fn contact_row<R: Real>(
    c: &ContactInputs<R>,
    f_x: &mut [R],
    f_z: &mut [R],
    f_t: &mut [R],
    f_a: &mut [R],
    normal: &mut [R],
    friction_out: &mut [R],
    friction_damping: [&mut [R]; 2],
    friction_slope: [&mut [R]; SLOPE_ROWS],
    any_stiff: &mut bool,
    worst_penetration: &mut [R],
) {
    let lanes = f_x.len();
    let mut kernel = ContactKernel {
        c,
        out: ContactOutputs {
            f_x,
            f_z,
            f_t,
            f_a,
            normal,
            friction: friction_out,
            friction_damping,
            friction_slope,
            any_stiff,
            worst_penetration,
        },
    };
    by_tiers(lanes, c.integ, &mut kernel);
}

/// A row function's work on one block of lanes, for `by_tiers`.
pub(super) trait BlockKernel {
    /// Whether the kernel runs blocks of `PAIR_BLOCK` lanes under AVX-512 (two registers'
    /// chains in flight). The gap element does not: its blocks of that width stayed on the stack
    /// and ran 1.5 times slower (docs/PERFORMANCE.md, "The sweeps' windows in registers").
    const PAIRS: bool;
    /// Lanes l0..l0 + W, under Houbolt's scheme where `HOUBOLT`, else Newmark's.
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize);
}

/// Lanes per block under AVX-512 of the kernels with `BlockKernel::PAIRS`.
const PAIR_BLOCK: usize = 2 * BLOCK;

/// The integrator a block runs, a constant in each copy.
#[inline(always)]
pub(super) fn block_integrator<const HOUBOLT: bool>() -> Integrator {
    if HOUBOLT {
        Integrator::Houbolt
    } else {
        Integrator::Newmark
    }
}

/// Runs `kernel` on a row of `lanes` lanes: the full and quarter blocks in the widest vector unit,
/// then the rest a lane at a time, each block with the integrator a constant.
#[inline(always)]
pub(super) fn by_tiers<K: BlockKernel>(lanes: usize, integ: Integrator, kernel: &mut K) {
    let [full, quarter] = tiers(lanes);
    let pairs = if K::PAIRS && chosen_width() == Width::Avx512 {
        lanes / PAIR_BLOCK * PAIR_BLOCK
    } else {
        0
    };
    let houbolt = integ == Integrator::Houbolt;
    crate::simd::widest(
        #[inline(always)]
        || {
            for l0 in (0..pairs).step_by(PAIR_BLOCK) {
                block_of::<K, PAIR_BLOCK>(kernel, houbolt, l0);
            }
            for l0 in (pairs..full).step_by(BLOCK) {
                block_of::<K, BLOCK>(kernel, houbolt, l0);
            }
            for l0 in (full..quarter).step_by(BLOCK / 4) {
                block_of::<K, { BLOCK / 4 }>(kernel, houbolt, l0);
            }
        },
    );
    for l0 in quarter..lanes {
        block_of::<K, 1>(kernel, houbolt, l0);
    }
}

#[inline(always)]
fn block_of<K: BlockKernel, const W: usize>(kernel: &mut K, houbolt: bool, l0: usize) {
    if houbolt {
        kernel.block::<W, true>(l0);
    } else {
        kernel.block::<W, false>(l0);
    }
}

struct BaseKernel<'a, 'b, R> {
    c: &'a BaseInputs<'b, R>,
    out: [&'a mut [R]; 4],
}

impl<R: Real> BlockKernel for BaseKernel<'_, '_, R> {
    const PAIRS: bool = true;

    #[inline(always)]
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize) {
        base_block::<R, W, HOUBOLT>(self.c, l0, &mut self.out);
    }
}

struct ContactKernel<'a, 'b, R> {
    c: &'a ContactInputs<'b, R>,
    out: ContactOutputs<'a, R>,
}

impl<R: Real> BlockKernel for ContactKernel<'_, '_, R> {
    const PAIRS: bool = false;

    #[inline(always)]
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize) {
        contact_block::<R, W, HOUBOLT>(self.c, l0, &mut self.out);
    }
}

/// What `contact_row` writes, all lanes.
struct ContactOutputs<'a, R> {
    f_x: &'a mut [R],
    f_z: &'a mut [R],
    f_t: &'a mut [R],
    f_a: &'a mut [R],
    normal: &'a mut [R],
    friction: &'a mut [R],
    /// The friction's implicit slopes e (torsion, axial; `LaneDampers`), written where implicit.
    friction_damping: [&'a mut [R]; 2],
    /// The friction's linearisation for `Batch::friction_correction` (`SlopeRow`): the
    /// stiffness where implicit, the rest where stiff.
    friction_slope: [&'a mut [R]; SLOPE_ROWS],
    /// Set where some block wrote a positive stiffness.
    any_stiff: &'a mut bool,
    worst_penetration: &'a mut [R],
}

/// The gap element on lanes l0..l0 + W.
#[inline(always)]
fn contact_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &ContactInputs<R>,
    l0: usize,
    out: &mut ContactOutputs<R>,
) {
    let integ = block_integrator::<HOUBOLT>();
    let dt = c.dt;
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    // Not `map`: its closure would be compiled without the caller's vector unit.
    let rows3 = |r: &[&[R]; 3]| [get(r[0]), get(r[1]), get(r[2])];
    let (xs, zs) = (rows3(&c.x), rows3(&c.z));
    let (x_static, z_static) = (get(c.x_static), get(c.z_static));
    let (reaction_x, reaction) = (get(c.reaction_x), get(c.reaction));
    let (clearance, stiffness, damping) = (get(c.clearance), get(c.stiffness), get(c.damping));
    let (friction, axial_friction, radius_c) =
        (get(c.friction), get(c.axial_friction), get(c.radius));
    let (yields, omega, speed) = (get(c.yields), get(c.omega), get(c.speed));
    let (mut f_t, mut f_a, mut worst) = (get(out.f_t), get(out.f_a), get(out.worst_penetration));
    let zero = [R::zero(); W];
    let (mut f_x, mut f_z, mut normal, mut friction_out) = (zero, zero, zero, zero);
    let (mut damping_t, mut damping_a) = (zero, zero);
    let (mut stiffness_out, mut slip_speed) = (zero, zero);
    let (mut normal_x, mut normal_z) = (zero, zero);
    let [lateral_compliance, torsion_compliance, axial_compliance] = c.compliance;
    let damper_coefficient = c.implicit.unwrap_or(R::zero());
    let stiff_slope = R::of(STIFF_SLOPE);
    for l in 0..W {
        let (dx, vx) = predict_values(xs[0][l], xs[1][l], xs[2][l], integ, dt);
        let (dz, vz) = predict_values(zs[0][l], zs[1][l], zs[2][l], integ, dt);
        // The offset from the hole's centre (a straight hole's: x_static = 0, exactly dx).
        let x = x_static[l] + dx;
        let z = z_static[l] + dz;
        let (clr, kw, cw) = (clearance[l], stiffness[l], damping[l]);
        let (mu, mu_axial, radius) = (friction[l], axial_friction[l], radius_c[l]);
        let rr = (x * x + z * z).sqrt();
        let e = rr - clr;
        let nx = x / rr.max(c.tiny);
        let nz = z / rr.max(c.tiny);
        let e_dot = vx * nx + vz * nz;
        let pushed = (kw * e.min(yields[l]) + cw * e_dot).max(R::zero());
        let fn_ = if e > R::zero() { pushed } else { R::zero() };
        // One slip velocity (circumferential and axial) sets the friction's direction, so a
        // turning rod's axial friction is small.
        let slip = omega[l] * radius + (vx * nz - vz * nx);
        let va = speed[l];
        let slip2 = slip * slip + va * va + c.vreg2;
        let inv_slip = R::one() / slip2.sqrt();
        let ft = -mu * fn_ * slip * inv_slip;
        let fa = -mu_axial * fn_ * va * inv_slip;
        // Each chain's slope in its own speed, −∂F/∂v = μ·N·(v_other² + v_reg²)/S³, times the
        // scheme's damper coefficient (the torsion's in torque per angular speed: r² more).
        let inv_slip3 = inv_slip * inv_slip * inv_slip;
        let slope_scale = damper_coefficient * fn_ * inv_slip3;
        damping_t[l] = slope_scale * mu * radius * radius * (va * va + c.vreg2);
        damping_a[l] = slope_scale * mu_axial * (slip * slip + c.vreg2);
        // The torsion's slope in the circumferential slip, β·c = β·μ·N·(v_a² + v_reg²)/S³, as a
        // stiffness on the slip's increment part (v − vₚ = β·(Δ − Δₚ) under either scheme), for
        // the correction after the solves. Only a node whose largest slope, β·N·max(μ, μ_a)/S,
        // is stiff against its summed compliance takes it (`STIFF_SLOPE`); elsewhere it is 0.
        let beta_c = slope_scale * mu * (va * va + c.vreg2);
        slip_speed[l] = slip;
        let compliance =
            lateral_compliance + radius * radius * torsion_compliance + axial_compliance;
        let ratio = slope_scale * mu.max(mu_axial) * slip2 * compliance;
        stiffness_out[l] = if ratio > stiff_slope {
            beta_c
        } else {
            R::zero()
        };
        normal_x[l] = nx;
        normal_z[l] = nz;
        // The static reaction balanced gravity; only the change acts on the offset.
        // The lateral rows' first writer (from zero, as the WGSL's).
        f_x[l] = R::zero() - reaction_x[l] - fn_ * nx + ft * nz;
        f_z[l] = R::zero() - reaction[l] - fn_ * nz - ft * nx;
        f_t[l] = f_t[l] + ft * radius;
        f_a[l] = f_a[l] + fa;
        normal[l] = fn_;
        friction_out[l] = fa;
        // The running maximum carries a NaN or ∞ once seen (as the WGSL's).
        let w = worst[l];
        worst[l] = if e > w || !e.is_finite() { e } else { w };
    }
    let rows = l0..l0 + W;
    out.f_x[rows.clone()].copy_from_slice(&f_x);
    out.f_z[rows.clone()].copy_from_slice(&f_z);
    out.f_t[rows.clone()].copy_from_slice(&f_t);
    out.f_a[rows.clone()].copy_from_slice(&f_a);
    out.normal[rows.clone()].copy_from_slice(&normal);
    out.friction[rows.clone()].copy_from_slice(&friction_out);
    if c.implicit.is_some() {
        out.friction_damping[0][rows.clone()].copy_from_slice(&damping_t);
        out.friction_damping[1][rows.clone()].copy_from_slice(&damping_a);
        let slope = &mut out.friction_slope;
        slope[SlopeRow::Stiffness as usize][rows.clone()].copy_from_slice(&stiffness_out);
        // The rest of the linearisation only where a lane of the block takes it (the
        // correction reads a node's rows only where its stiffness is positive).
        if stiffness_out.iter().any(|&k| k > R::zero()) {
            *out.any_stiff = true;
            let (ts, us) = (rows3(&c.torsion), rows3(&c.axial));
            let (mut lateral_pred, mut torsion_pred, mut axial_pred) = (zero, zero, zero);
            for l in 0..W {
                let inc = |h: &[[R; W]; 3]| predicted_increment(h[1][l], h[2][l], integ, dt);
                lateral_pred[l] = inc(&xs) * normal_z[l] - inc(&zs) * normal_x[l];
                torsion_pred[l] = radius_c[l] * inc(&ts);
                axial_pred[l] = inc(&us);
            }
            let mut put = |row: SlopeRow, block: &[R; W]| {
                slope[row as usize][rows.clone()].copy_from_slice(block);
            };
            put(SlopeRow::NormalX, &normal_x);
            put(SlopeRow::NormalZ, &normal_z);
            put(SlopeRow::LateralPredicted, &lateral_pred);
            put(SlopeRow::TorsionPredicted, &torsion_pred);
            put(SlopeRow::AxialPredicted, &axial_pred);
            put(SlopeRow::SlipSpeed, &slip_speed);
        }
    }
    out.worst_penetration[rows].copy_from_slice(&worst);
}
