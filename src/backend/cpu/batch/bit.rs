//! The bit's pass, twin of step.wgsl's `bit_forces`: the bit–coal law (`Params::bit_law`) on the
//! bit's DOFs, each pick's share with its perturbation ξ_j, the resisting torque, the weight on
//! bit and the lateral bit force (eqs. 8–10). `depth_of_cut` reads and writes each lane's rock
//! profile (`model::rock_surface`, twin of shaders/rock_surface.wgsl).

use super::forces::{block_integrator, by_tiers, BlockKernel};
use super::{r, Batch};
use crate::integrate::system::{history_row, predict_values};
use crate::model::params::BitLaw;
use crate::model::rock_surface::{advance_bit, crossing, cutter_spot, depth_at, settle, RockRows};
use crate::real::Real;
use crate::setup::tables::{DriveState, Tables};

impl<R: Real> Batch<'_, R> {
    /// The bit–coal law at the predicted state (`model::bit`).
    ///
    /// `rate`: W = c_bit·v_bit + s·W₀·ξ̄, whose damper part c_bit·q̂̇ is in the effective matrix,
    /// so only the rest is explicit here; during bounce the implicit damper is cancelled.
    /// `prescribed` and `depth_of_cut` are explicit (no damper: c_bit = 0).
    pub(super) fn bit_forces(&mut self, d: &DriveState) {
        let t = self.tables;
        let lanes = self.lanes;
        let bit = t.nodes - 1;
        // The knot fraction per lane (each lane has its own knot length), as f64 then cast, as
        // the per-lane loop had it.
        for (l, ip) in self.params.iter().enumerate() {
            let knot_steps = ip.perturbation_knot_steps;
            self.knot_fraction[l] =
                R::of(((self.step + 1) % knot_steps) as f64 / knot_steps as f64);
        }
        let w = 2 * bit * lanes;
        let mut kernel = BitKernel {
            c: BitInputs {
                tables: t,
                drive: [r::<R>(d.s), r::<R>(d.s_dot), r::<R>(d.phase)],
                inv_picks: R::one() / R::of(t.pick_radius.len() as f64),
                torsion: history_row(&self.torsion, bit, lanes),
                axial: history_row(&self.axial, bit, lanes),
                axial_speed: &self.axial_speed_pred[bit * lanes..(bit + 1) * lanes],
                bit_damping: &self.bit_damping,
                bit_torque: &self.bit_torque,
                bit_weight: &self.bit_weight,
                contact_weight: &self.bit_contact[0],
                contact_torque: &self.bit_contact[1],
                knot_fraction: &self.knot_fraction,
                xi_prev: &self.xi_prev,
                xi_next: &self.xi_next,
                lanes,
            },
            out: BitOutputs {
                f_axial: &mut self.f_axial[bit * lanes..(bit + 1) * lanes],
                f_torsion: &mut self.f_torsion[bit * lanes..(bit + 1) * lanes],
                f_x: &mut self.f_x[w..w + lanes],
                f_z: &mut self.f_z[w..w + lanes],
                bouncing: &mut self.bouncing,
                rock: &mut self.rock,
            },
        };
        by_tiers(lanes, t.integrator, &mut kernel);
    }
}

/// What the bit's law reads: the bit DOF's history rows, this step's predicted axial speed there,
/// each lane's nominal loads and perturbation knots.
struct BitInputs<'a, R> {
    tables: &'a Tables<R>,
    /// s, ṡ and the nominal bit angle.
    drive: [R; 3],
    inv_picks: R,
    torsion: (&'a [R], &'a [R], &'a [R]),
    axial: (&'a [R], &'a [R], &'a [R]),
    axial_speed: &'a [R],
    bit_damping: &'a [R],
    bit_torque: &'a [R],
    bit_weight: &'a [R],
    contact_weight: &'a [R],
    contact_torque: &'a [R],
    knot_fraction: &'a [R],
    xi_prev: &'a [R],
    xi_next: &'a [R],
    lanes: usize,
}

/// What the bit's law writes: the bit's rows of the force vectors, whether each lane's bit
/// left the face, and the rock profile the cutters leave.
struct BitOutputs<'a, R> {
    f_axial: &'a mut [R],
    f_torsion: &'a mut [R],
    f_x: &'a mut [R],
    f_z: &'a mut [R],
    bouncing: &'a mut [bool],
    rock: &'a mut RockRows<R>,
}

struct BitKernel<'a, R> {
    c: BitInputs<'a, R>,
    out: BitOutputs<'a, R>,
}

impl<R: Real> BlockKernel for BitKernel<'_, R> {
    const PAIRS: bool = true;

    #[inline(always)]
    fn block<const W: usize, const HOUBOLT: bool>(&mut self, l0: usize) {
        match self.c.tables.bit_law {
            BitLaw::Rate => rate_block::<R, W, HOUBOLT>(&self.c, l0, &mut self.out),
            BitLaw::Prescribed => prescribed_block::<R, W, HOUBOLT>(&self.c, l0, &mut self.out),
            BitLaw::DepthOfCut => depth_of_cut_block::<R, W, HOUBOLT>(&self.c, l0, &mut self.out),
        }
    }
}

/// The bit's angle θ = Ω∫s + φ and its twist φ = q̂ − s·T₀·g (the quasi-static split's part
/// and the state's), per lane, in the WGSL's order.
#[inline(always)]
fn bit_angles<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &BitInputs<R>,
    l0: usize,
) -> ([R; W], [R; W]) {
    let t = c.tables;
    let integ = block_integrator::<HOUBOLT>();
    let bit = t.nodes - 1;
    let [s, _, phase] = c.drive;
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let (ta, tb, tc) = (get(c.torsion.0), get(c.torsion.1), get(c.torsion.2));
    let t0 = get(c.bit_torque);
    let (mut angle, mut twist) = ([R::zero(); W], [R::zero(); W]);
    for l in 0..W {
        let (q_bit, _) = predict_values(ta[l], tb[l], tc[l], integ, t.dt);
        let wound = s * t0[l] * t.torsion_green[bit];
        angle[l] = phase - wound + q_bit;
        twist[l] = q_bit - wound;
    }
    (angle, twist)
}

/// The perturbation ξ_j of pick j on lanes l0..l0 + W, between its knots.
#[inline(always)]
fn pick_xi<R: Real, const W: usize>(c: &BitInputs<R>, j: usize, l0: usize) -> [R; W] {
    let row = j * c.lanes + l0;
    let xa: [R; W] = c.xi_prev[row..row + W].try_into().expect("W lanes");
    let xb: [R; W] = c.xi_next[row..row + W].try_into().expect("W lanes");
    let frac: [R; W] = c.knot_fraction[l0..l0 + W].try_into().expect("W lanes");
    std::array::from_fn(|l| xa[l] + frac[l] * (xb[l] - xa[l]))
}

/// Pick j's direction π + α_j (eq. 9), α_j = α_j0 + θ, from θ's sine and cosine.
#[inline(always)]
fn pick_direction<R: Real>(t: &Tables<R>, j: usize, sin_a: R, cos_a: R) -> (R, R) {
    let (cos0, sin0) = (t.pick_cos0[j], t.pick_sin0[j]);
    (cos0 * cos_a - sin0 * sin_a, sin0 * cos_a + cos0 * sin_a)
}

/// Adds the bit's loads to its rows and marks the lanes that bounced.
#[inline(always)]
fn write_bit<R: Real, const W: usize>(
    out: &mut BitOutputs<R>,
    l0: usize,
    loads: [[R; W]; 4],
    bouncing: [bool; W],
) {
    let rows = l0..l0 + W;
    for (row, block) in [
        &mut *out.f_axial,
        &mut *out.f_torsion,
        &mut *out.f_x,
        &mut *out.f_z,
    ]
    .into_iter()
    .zip(&loads)
    {
        row[rows.clone()].copy_from_slice(block);
    }
    out.bouncing[rows].copy_from_slice(&bouncing);
}

/// The picks' sums on lanes l0..l0 + W under `rate` and `prescribed` (WGSL's `pick_sums`):
/// pick j's tangential force (T₀/Σr)·(base + s·ξ_j) (base v_bit/V, or s), the torque, Σξ_j and
/// the radial pushes along π + α_j. The angles' sine and cosine stay libm's, a lane at a time.
struct PickSums<R, const W: usize> {
    torque: [R; W],
    xi_sum: [R; W],
    fx: [R; W],
    fz: [R; W],
}

#[inline(always)]
fn pick_sums<R: Real, const W: usize>(
    c: &BitInputs<R>,
    l0: usize,
    angle: &[R; W],
    t0: &[R; W],
    base: [R; W],
) -> PickSums<R, W> {
    let t = c.tables;
    let [s, _, _] = c.drive;
    let (mut sin_a, mut cos_a) = ([R::zero(); W], [R::zero(); W]);
    for l in 0..W {
        (sin_a[l], cos_a[l]) = (angle[l].sin(), angle[l].cos());
    }
    let tangential_unit: [R; W] = std::array::from_fn(|l| t0[l] * t.inv_radius_sum);
    let zero = [R::zero(); W];
    let mut sums = PickSums {
        torque: zero,
        xi_sum: zero,
        fx: zero,
        fz: zero,
    };
    for j in 0..t.pick_radius.len() {
        let xi = pick_xi::<R, W>(c, j, l0);
        let radius = t.pick_radius[j];
        for l in 0..W {
            let tangential = tangential_unit[l] * (base[l] + s * xi[l]);
            sums.torque[l] = sums.torque[l] + radius * tangential;
            sums.xi_sum[l] = sums.xi_sum[l] + xi[l];
            let (ca, sa) = pick_direction(t, j, sin_a[l], cos_a[l]);
            let radial = t.radial_ratio * tangential;
            sums.fx[l] = sums.fx[l] - radial * ca;
            sums.fz[l] = sums.fz[l] - radial * sa;
        }
    }
    sums
}

/// `rate` on lanes l0..l0 + W, a lane's operations those of WGSL's `rate_bit_forces` in its
/// order: where the bit advances (v_bit > 0) the pick loads (`pick_sums` with base v_bit/V),
/// else only the implicit face damper's history term.
#[inline(always)]
fn rate_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &BitInputs<R>,
    l0: usize,
    out: &mut BitOutputs<R>,
) {
    let t = c.tables;
    let integ = block_integrator::<HOUBOLT>();
    let bit = t.nodes - 1;
    let [s, s_dot, _] = c.drive;
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let (aa, ab, ac) = (get(c.axial.0), get(c.axial.1), get(c.axial.2));
    let (v_bit, c_bit) = (get(c.axial_speed), get(c.bit_damping));
    let (t0, w0) = (get(c.bit_torque), get(c.bit_weight));
    let (f_axial, f_torsion) = (get(out.f_axial), get(out.f_torsion));
    let (f_x, f_z) = (get(out.f_x), get(out.f_z));
    let cutting: [bool; W] = std::array::from_fn(|l| v_bit[l] > R::zero());
    let (angle, _) = bit_angles::<R, W, HOUBOLT>(c, l0);
    let depth_ratio: [R; W] = std::array::from_fn(|l| v_bit[l] / t.feed);
    let PickSums {
        torque,
        xi_sum,
        fx,
        fz,
    } = pick_sums::<R, W>(c, l0, &angle, &t0, depth_ratio);
    let mut new = [f_axial, f_torsion, f_x, f_z];
    for l in 0..W {
        if cutting[l] {
            // −W's explicit part: −c_bit·(s·V − ṡ·W₀·g) − s·W₀·ξ̄; with the split's +s·W₀ the
            // nominal cancels (c_bit·V = W₀).
            let explicit_weight = c_bit[l] * (s * t.feed - s_dot * w0[l] * t.axial_green[bit])
                + s * w0[l] * xi_sum[l] * c.inv_picks;
            new[0][l] = f_axial[l] - explicit_weight;
            new[1][l] = f_torsion[l] - torque[l];
            new[2][l] = f_x[l] + fx[l];
            new[3][l] = f_z[l] + fz[l];
        } else {
            // No load on the bit: the split's nominal terms stay, the implicit damper goes.
            let (_, q_dot) = predict_values(aa[l], ab[l], ac[l], integ, t.dt);
            new[0][l] = f_axial[l] + c_bit[l] * q_dot;
        }
    }
    write_bit(out, l0, new, cutting.map(|c| !c));
}

/// `prescribed` on lanes l0..l0 + W (WGSL's `prescribed_bit_forces`): W = s·W₀·(1 + ξ̄) and pick
/// j's tangential force s·(T₀/Σr)·(1 + ξ_j), whatever the bit does; it never bounces.
#[inline(always)]
fn prescribed_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &BitInputs<R>,
    l0: usize,
    out: &mut BitOutputs<R>,
) {
    let [s, _, _] = c.drive;
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let (t0, w0) = (get(c.bit_torque), get(c.bit_weight));
    let (f_axial, f_torsion) = (get(out.f_axial), get(out.f_torsion));
    let (f_x, f_z) = (get(out.f_x), get(out.f_z));
    let (angle, _) = bit_angles::<R, W, HOUBOLT>(c, l0);
    let PickSums {
        torque,
        xi_sum,
        fx,
        fz,
    } = pick_sums::<R, W>(c, l0, &angle, &t0, [s; W]);
    let mut new = [f_axial, f_torsion, f_x, f_z];
    for l in 0..W {
        let weight = s * w0[l] + s * w0[l] * xi_sum[l] * c.inv_picks;
        new[0][l] = f_axial[l] - weight;
        new[1][l] = f_torsion[l] - torque[l];
        new[2][l] = f_x[l] + fx[l];
        new[3][l] = f_z[l] + fz[l];
    }
    write_bit(out, l0, new, [false; W]);
}

/// `depth_of_cut` on lanes l0..l0 + W (WGSL's `depth_of_cut_bit_forces`): each pick cuts the
/// depth d_j between the bit and the surface the pick ahead of it left, W_c/δ·d_j·(1 + ξ_j) on
/// the bit's axis and (T_c/Σr)·(n·d_j/δ)·(1 + ξ_j) around it, with its share of the wear flats'
/// W_f and T_f, where d_j > 0; where it cuts it records the surface it leaves. The bit
/// bounces where no pick cuts.
#[inline(always)]
fn depth_of_cut_block<R: Real, const W: usize, const HOUBOLT: bool>(
    c: &BitInputs<R>,
    l0: usize,
    out: &mut BitOutputs<R>,
) {
    let t = c.tables;
    let integ = block_integrator::<HOUBOLT>();
    let bit = t.nodes - 1;
    let [s, _, _] = c.drive;
    let get = |v: &[R]| -> [R; W] { v[l0..l0 + W].try_into().expect("W lanes") };
    let (aa, ab, ac) = (get(c.axial.0), get(c.axial.1), get(c.axial.2));
    let (t0, w0) = (get(c.bit_torque), get(c.bit_weight));
    let (wf, tf) = (get(c.contact_weight), get(c.contact_torque));
    let (f_axial, f_torsion) = (get(out.f_axial), get(out.f_torsion));
    let (f_x, f_z) = (get(out.f_x), get(out.f_z));
    let (angle, twist) = bit_angles::<R, W, HOUBOLT>(c, l0);
    let picks = R::of(t.pick_radius.len() as f64);
    let lanes = c.lanes;
    let p = &t.profile;
    let rock = &mut *out.rock;
    let mut new = [f_axial, f_torsion, f_x, f_z];
    let mut bouncing = [true; W];
    for l in 0..W {
        let lane = l0 + l;
        let (q_axial, _) = predict_values(aa[l], ab[l], ac[l], integ, t.dt);
        // The bit's axial offset from the nominal feed, then from the helix it cuts.
        let offset = q_axial - s * w0[l] * t.axial_green[bit];
        let w = offset - t.feed_per_rad * twist[l];
        let last = [
            rock.bit_turn[lane],
            rock.bit_angle[lane],
            rock.bit_level[lane],
        ];
        let pos = advance_bit(angle[l], w, last, p);
        rock.bit_turn[lane] = pos.turn;
        rock.bit_angle[lane] = pos.angle;
        rock.bit_level[lane] = pos.level;
        let (sin_a, cos_a) = (angle[l].sin(), angle[l].cos());
        let cut_unit = (w0[l] - wf[l]) * t.inv_advance;
        let tangential_unit = (t0[l] - tf[l]) * t.inv_radius_sum * picks * t.inv_advance;
        let (contact_w, contact_t) = (wf[l] * c.inv_picks, tf[l] * c.inv_picks);
        let (mut weight, mut torque, mut fx, mut fz) = (R::zero(), R::zero(), R::zero(), R::zero());
        for j in 0..t.pick_radius.len() {
            let spot = cutter_spot(&pos, t.pick_bins[j], p);
            let depth = depth_at(
                &pos,
                &spot,
                |b| (rock.surface[b * lanes + lane], rock.turns[b * lanes + lane]),
                p,
            );
            let cutting = depth > R::zero();
            if cutting {
                let row = j * lanes + lane;
                let frac = c.knot_fraction[lane];
                let xi = c.xi_prev[row] + frac * (c.xi_next[row] - c.xi_prev[row]);
                let load = R::one() + xi;
                weight = weight + cut_unit * depth * load + contact_w;
                let tangential = tangential_unit * depth * load;
                torque = torque + t.pick_radius[j] * tangential + contact_t;
                let (ca, sa) = pick_direction(t, j, sin_a, cos_a);
                let radial = t.radial_ratio * tangential;
                fx = fx - radial * ca;
                fz = fz - radial * sa;
                bouncing[l] = false;
            }
            if let Some(crossed) = crossing(&pos, &spot, p) {
                let at = |k: usize| (3 * j + k) * lanes + lane;
                let mut pending = [0, 1, 2].map(|k| rock.pending[at(k)]);
                let (surface, turns) = (&mut rock.surface, &mut rock.turns);
                settle(&mut pending, crossed, pos.turn, cutting, |b, e, turn| {
                    surface[b * lanes + lane] = e;
                    turns[b * lanes + lane] = turn;
                });
                for (k, v) in pending.into_iter().enumerate() {
                    rock.pending[at(k)] = v;
                }
            }
        }
        new[0][l] = f_axial[l] - weight;
        new[1][l] = f_torsion[l] - torque;
        new[2][l] = f_x[l] + fx;
        new[3][l] = f_z[l] + fz;
    }
    write_bit(out, l0, new, bouncing);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::bit::CuttingLaw;
    use crate::model::instance::InstanceParams;
    use crate::model::params::Params;

    /// The bit's axial load and torque (what `bit_forces` takes from its rows) and whether it
    /// bounced, one step after rest with the bit moved by `shift` (m) towards the face.
    fn loads_with_bit_at(p: &Params, shift: f64) -> (f64, f64, bool) {
        let tables = Tables::<f64>::new(p);
        let mut batch = Batch::new(&tables, vec![InstanceParams::new(p, 1, 0)]);
        let bit = tables.nodes - 1;
        // Houbolt's history (u, Δ, Δ₋₁) at rest: the predicted position moves with u.
        batch.axial.h[0][bit] += shift;
        batch.f_axial.fill(0.0);
        batch.f_torsion.fill(0.0);
        batch.bit_forces(&tables.drive(1));
        (
            -batch.f_axial[bit],
            -batch.f_torsion[bit],
            batch.bouncing[0],
        )
    }

    fn quiet_paper() -> Params {
        let mut p = Params::paper();
        p.perturbation_std = 0.0;
        p
    }

    #[test]
    fn a_steady_bit_carries_the_nominal_loads_and_each_mm_deeper_adds_the_cutting_stiffness() {
        let p = quiet_paper();
        let law = CuttingLaw::new(&p);
        let (w, t, bounced) = loads_with_bit_at(&p, 0.0);
        assert!(!bounced);
        // One step of rotation past rest: the cutters' depths are δ/n to f64 rounding.
        assert!(
            (w / law.weight_on_bit_n - 1.0).abs() < 1e-9,
            "{w} against {}",
            law.weight_on_bit_n
        );
        assert!(
            (t / law.torque_n_m - 1.0).abs() < 1e-9,
            "{t} against {}",
            law.torque_n_m
        );
        let stiffness = p.picks as f64 * law.cutting_weight_n / law.depth_of_cut_m;
        let (deeper, _, _) = loads_with_bit_at(&p, 1e-4);
        assert!(
            ((deeper - w) / (stiffness * 1e-4) - 1.0).abs() < 1e-9,
            "{deeper}"
        );
    }

    #[test]
    fn the_face_never_pulls_the_bit_and_a_bit_off_the_face_bounces() {
        let p = quiet_paper();
        let law = CuttingLaw::new(&p);
        let per_pick = law.depth_of_cut_m / p.picks as f64;
        for k in 0..=60 {
            let shift = -2.0 * per_pick + k as f64 * per_pick / 20.0;
            let (w, t, bounced) = loads_with_bit_at(&p, shift);
            assert!(w >= 0.0 && t >= 0.0, "shift {shift}: W = {w}, T = {t}");
            if shift < -per_pick {
                assert!(bounced && w == 0.0 && t == 0.0, "shift {shift}: W = {w}");
            } else if shift > -per_pick * (1.0 - 1e-9) {
                // Every pick still cuts: the cutting part falls linearly to the wear flats'.
                let expected =
                    law.contact_weight_n + law.cutting_weight_n * (1.0 + shift / per_pick);
                assert!(
                    !bounced && (w - expected).abs() < 1e-6 * law.weight_on_bit_n,
                    "{w} against {expected}"
                );
            }
        }
    }
}
