//! The step: one time step of a batch of instances of one rod, lane-major (structure of arrays)
//! so that every inner loop runs over instances and vectorises. `shaders/step.wgsl` mirrors it
//! function for function with one invocation per instance.
//!
//! State kept relative to the nominal motion: torsion φ = θ − Ω∫s, axial u = y − V∫s, and both
//! further split as s(t)·q_qs + q̂ where q_qs = K⁻¹·F_nominal is the quasi-static response to the
//! nominal bit load; the state holds q̂, which stays small, so f32 keeps its digits. Lateral and
//! axial states are likewise offsets from the static equilibrium under gravity, whose forces
//! (gravity against the static wall reaction) cancel exactly and so never enter the step.

use crate::integrate::system::{
    history_row, integrate_system, predict, predict_values, History, Scheme,
};
use crate::model::instance::InstanceParams;
use crate::observe::{self, slot, Observables, Sample};
use crate::real::Real;
use crate::setup::perturbation::{knot_normal, ou_step};
use crate::setup::tables::{DriveState, Tables};
use crate::setup::InitialState;

/// A batch of `lanes` instances of one rod.
pub struct Batch<'t, R> {
    pub tables: &'t Tables<R>,
    pub lanes: usize,
    pub params: Vec<InstanceParams>,
    /// Static lateral z-plane state per lane (all lateral DOFs), the vibration radius's origin.
    pub static_lateral: Vec<R>,
    /// The wall's static reaction (z) at each rod node per lane, which balanced gravity there.
    pub static_reaction: Vec<R>,
    pub torsion: History<R>,
    pub axial: History<R>,
    pub lateral_x: History<R>,
    pub lateral_z: History<R>,
    pub xi_prev: Vec<R>,
    pub xi_next: Vec<R>,
    pub acc: Vec<R>,
    pub step: u32,
    // Scratch, reused every step.
    f_torsion: Vec<R>,
    f_axial: Vec<R>,
    f_x: Vec<R>,
    f_z: Vec<R>,
    combo: Vec<R>,
    solved: Vec<R>,
    /// Physical angular and axial speeds at the predicted state, per node.
    omega_pred: Vec<R>,
    axial_speed_pred: Vec<R>,
    /// Normal force and penetration per rod node from this step's contact pass.
    normal: Vec<R>,
    penetration: Vec<R>,
    /// Per lane: the largest penetration of this step's contact pass (NaN-carrying), for
    /// `check_divergence`.
    worst_penetration: Vec<R>,
    bouncing: Vec<bool>,
    /// Axial friction force per rod node from this step's contact pass.
    axial_friction: Vec<R>,
    /// Per lane, for observation: the largest radius and penetration anywhere, and the rod's
    /// friction and normal-force sums.
    rod_sums: [Vec<R>; 4],
    /// Per lane: the face's damper c_bit, and the axial effective matrix's last inverse pivot
    /// with c_bit added to the bit's diagonal.
    bit_damping: Vec<R>,
    axial_last_inv: Vec<R>,
    /// The wall (or stabilizer) each rod node meets, per node and lane, so that the contact
    /// loop reads unit-stride rows instead of branching per lane: clearance, stiffness,
    /// damping, circumferential and axial friction, contact radius, yield.
    contact: ContactRows<R>,
    /// Per lane: the nominal bit torque T₀ and weight W₀.
    bit_torque: Vec<R>,
    bit_weight: Vec<R>,
    /// Velocities at n+1 (for observation), per node.
    v_axial_new: Vec<R>,
    v_torsion_new: Vec<R>,
    v_lateral: Vec<R>,
}

#[inline(always)]
fn r<R: Real>(x: f64) -> R {
    R::of(x)
}

impl<'t, R: Real> Batch<'t, R> {
    /// A batch at rest in static equilibrium under gravity.
    pub fn new(tables: &'t Tables<R>, params: Vec<InstanceParams>) -> Self {
        let lanes = params.len();
        let n = tables.nodes;
        let InitialState {
            static_lateral,
            static_reaction,
            xi_prev,
            xi_next,
            acc,
            bit_damping,
            axial_last_inv,
            torsion_history,
            axial_history,
        } = InitialState::new(tables, &params);
        let zeros = |k: usize| vec![R::zero(); k * lanes];
        let contact = ContactRows::new(tables, &params);
        let bit_torque = params
            .iter()
            .map(|ip| R::of(ip.bit_torque_n_m as f64))
            .collect();
        let bit_weight = params
            .iter()
            .map(|ip| R::of(ip.bit_weight_n as f64))
            .collect();
        Batch {
            tables,
            lanes,
            torsion: History { h: torsion_history },
            axial: History { h: axial_history },
            lateral_x: History::at_rest(zeros(2 * n), tables.integrator),
            lateral_z: History::at_rest(zeros(2 * n), tables.integrator),
            static_lateral,
            static_reaction,
            params,
            xi_prev,
            xi_next,
            acc,
            step: 0,
            f_torsion: zeros(n),
            f_axial: zeros(n),
            f_x: zeros(2 * n),
            f_z: zeros(2 * n),
            combo: zeros(2 * n),
            solved: zeros(2 * n),
            omega_pred: zeros(n),
            axial_speed_pred: zeros(n),
            normal: zeros(n),
            penetration: zeros(n),
            worst_penetration: vec![R::zero(); lanes],
            bouncing: vec![false; lanes],
            axial_friction: zeros(n),
            rod_sums: std::array::from_fn(|_| vec![R::zero(); lanes]),
            bit_damping,
            axial_last_inv,
            contact,
            bit_torque,
            bit_weight,
            v_axial_new: zeros(n),
            v_torsion_new: zeros(n),
            v_lateral: zeros(2 * n),
        }
    }

    /// Advances every lane by one step, t[n] → t[n+1].
    pub fn step(&mut self) {
        let target = self.step + 1;
        let drive = self.tables.drive(target);
        self.advance_perturbations(target);
        self.base_forces(&drive);
        self.contact_forces();
        self.bit_forces(&drive);
        let t = self.tables;
        let lanes = self.lanes;
        let scheme = Scheme {
            integrator: t.integrator,
            dt: t.dt,
            damping: t.damping,
        };
        let face = Some((&self.bit_damping[..], &self.axial_last_inv[..]));
        integrate_system(
            &mut self.torsion,
            &t.torsion,
            &self.f_torsion,
            &mut self.combo,
            &mut self.solved,
            &mut self.v_torsion_new,
            None,
            scheme,
            lanes,
        );
        integrate_system(
            &mut self.axial,
            &t.axial,
            &self.f_axial,
            &mut self.combo,
            &mut self.solved,
            &mut self.v_axial_new,
            face,
            scheme,
            lanes,
        );
        integrate_system(
            &mut self.lateral_x,
            &t.lateral,
            &self.f_x,
            &mut self.combo,
            &mut self.solved,
            &mut self.v_lateral,
            None,
            scheme,
            lanes,
        );
        integrate_system(
            &mut self.lateral_z,
            &t.lateral,
            &self.f_z,
            &mut self.combo,
            &mut self.solved,
            &mut self.v_lateral,
            None,
            scheme,
            lanes,
        );
        self.step = target;
        self.check_divergence(target);
        if target > t.settle_steps {
            self.observe(&drive, (target - t.settle_steps) as f64);
        }
    }

    /// Runs `steps` steps, calling `sample` after each one; stops early once every lane has
    /// diverged (nothing is left to observe).
    pub fn run_with(&mut self, steps: u32, mut sample: impl FnMut(&Self)) {
        for _ in 0..steps {
            self.step();
            sample(self);
            if (0..self.lanes).all(|l| self.lane_diverged(l)) {
                break;
            }
        }
    }

    /// The accumulator slot that records the step lane `l` diverged at (0: healthy).
    fn diverged_slot(&self, l: usize) -> usize {
        (self.tables.measure.len() * slot::PER_POINT + slot::DIVERGED_STEP) * self.lanes + l
    }

    /// Whether lane `l`'s state has left its bounds; its observables are then frozen.
    pub fn lane_diverged(&self, l: usize) -> bool {
        self.acc[self.diverged_slot(l)] > R::zero()
    }

    /// Marks every lane whose state left its bounds at step `step` (`observe::state_diverged`
    /// on the bit DOF of each system and the largest penetration of this step's contact pass)
    /// and records the step; such a lane is observed no more.
    fn check_divergence(&mut self, step: u32) {
        let t = self.tables;
        let lanes = self.lanes;
        let bit = t.nodes - 1;
        let multiple = R::of(observe::DIVERGENCE_YIELD_MULTIPLE);
        for l in 0..lanes {
            if self.lane_diverged(l) {
                continue;
            }
            let probes = [
                self.torsion.h[0][bit * lanes + l],
                self.axial.h[0][bit * lanes + l],
                self.lateral_x.h[0][2 * bit * lanes + l],
                self.lateral_z.h[0][2 * bit * lanes + l],
            ];
            let bound = multiple * self.contact.yield_m[l];
            if observe::state_diverged(probes, self.worst_penetration[l], bound) {
                let k = self.diverged_slot(l);
                self.acc[k] = R::of(step as f64);
            }
        }
    }

    /// Perturbation knots: on a knot boundary the next knot is drawn (OU exact discretisation).
    fn advance_perturbations(&mut self, target: u32) {
        let lanes = self.lanes;
        for (l, ip) in self.params.iter().enumerate() {
            let k = ip.perturbation_knot_steps;
            if target.is_multiple_of(k) {
                let knot = target / k;
                for j in 0..self.tables.pick_radius.len() {
                    let prev = self.xi_next[j * lanes + l];
                    self.xi_prev[j * lanes + l] = prev;
                    let next = ou_step(ip, prev.f64() as f32, knot_normal(ip, j, knot + 1));
                    self.xi_next[j * lanes + l] = R::of(next as f64);
                }
            }
        }
    }

    /// Gravity, the nominal motion's inertia and the quasi-static split's correction terms.
    fn base_forces(&mut self, d: &DriveState) {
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
        self.f_x[..2 * n * lanes].fill(R::zero());
        self.f_z[..2 * n * lanes].fill(R::zero());
    }

    /// The dynamic gap element at every rod node: normal force with yield, regularised Coulomb
    /// friction around the circumference (lateral force and torque) and along the axis.
    ///
    /// Branch-free over lanes so that it vectorises: a node off the wall gets a zero normal
    /// force, which zeroes every force term (the same sums as skipping them), and the normal
    /// direction is taken of max(r, tiny) so that a centred rod gives 0, not NaN.
    fn contact_forces(&mut self) {
        let t = self.tables;
        let lanes = self.lanes;
        let vreg2 = t.friction_regularisation * t.friction_regularisation;
        let tiny = R::min_positive_value();
        let c = &self.contact;
        let (integ, dt) = (t.integrator, t.dt);
        // -f32::MAX as in the WGSL, not -∞: the same start on both sides.
        self.worst_penetration.fill(-R::max_value());
        for i in 0..t.cells {
            let w = 2 * i;
            let row = i * lanes..(i + 1) * lanes;
            let wrow = w * lanes..(w + 1) * lanes;
            let (xa, xb, xc) = history_row(&self.lateral_x, w, lanes);
            let (za, zb, zc) = history_row(&self.lateral_z, w, lanes);
            let inputs = ContactInputs {
                x: [xa, xb, xc],
                z: [za, zb, zc],
                z_static: &self.static_lateral[wrow.clone()],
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
            };
            contact_row(
                &inputs,
                &mut self.f_x[wrow.clone()],
                &mut self.f_z[wrow],
                &mut self.f_torsion[row.clone()],
                &mut self.f_axial[row.clone()],
                &mut self.normal[row.clone()],
                &mut self.axial_friction[row.clone()],
                &mut self.penetration[row],
                &mut self.worst_penetration,
            );
        }
    }

    /// Eqs. 8–10: the cutting law at the depth of cut δ = 2π·v_bit/Ω with each pick's share
    /// perturbed by ξ_j, the resisting torque, the weight on bit and the lateral bit force;
    /// nothing while the bit is off the face (δ ≤ 0, bit bounce).
    ///
    /// Axial: W = c_bit·v_bit + s·W₀·ξ̄. The damper's part c_bit·q̂̇ is in the effective matrix,
    /// so only the rest is explicit here; during bounce the implicit damper is cancelled.
    fn bit_forces(&mut self, d: &DriveState) {
        let t = self.tables;
        let lanes = self.lanes;
        let bit = t.nodes - 1;
        let wb = 2 * bit;
        let picks = t.pick_radius.len();
        let (s, s_dot) = (r::<R>(d.s), r::<R>(d.s_dot));
        let inv_picks = R::one() / R::of(picks as f64);
        for l in 0..lanes {
            let ip = &self.params[l];
            let k = bit * lanes + l;
            let c_bit = self.bit_damping[l];
            let v_bit = self.axial_speed_pred[k];
            let cutting = v_bit > R::zero();
            self.bouncing[l] = !cutting;
            let t0 = R::of(ip.bit_torque_n_m as f64);
            let w0 = R::of(ip.bit_weight_n as f64);
            if !cutting {
                let (_, q_dot) = predict(&self.axial, bit, l, lanes, t.integrator, t.dt);
                // No load on the bit: the split's nominal terms stay, the implicit damper goes.
                self.f_axial[k] = self.f_axial[k] + c_bit * q_dot;
                continue;
            }
            let knot_steps = ip.perturbation_knot_steps;
            let frac = R::of(((self.step + 1) % knot_steps) as f64 / knot_steps as f64);
            let depth_ratio = v_bit / t.feed;
            let (q_bit, _) = predict(&self.torsion, bit, l, lanes, t.integrator, t.dt);
            let angle = r::<R>(d.phase) - s * t0 * t.torsion_green[bit] + q_bit;
            let (sin_a, cos_a) = (angle.sin(), angle.cos());
            let tangential_unit = t0 * t.inv_radius_sum;
            let mut torque = R::zero();
            let mut xi_sum = R::zero();
            let mut fx = R::zero();
            let mut fz = R::zero();
            for j in 0..picks {
                let xa = self.xi_prev[j * lanes + l];
                let xb = self.xi_next[j * lanes + l];
                let xi = xa + frac * (xb - xa);
                let tangential = tangential_unit * (depth_ratio + s * xi);
                torque = torque + t.pick_radius[j] * tangential;
                xi_sum = xi_sum + xi;
                // α_j = α_j0 + θ_bit; eq. 9's direction π + α_j.
                let ca = t.pick_cos0[j] * cos_a - t.pick_sin0[j] * sin_a;
                let sa = t.pick_sin0[j] * cos_a + t.pick_cos0[j] * sin_a;
                let radial = t.radial_ratio * tangential;
                fx = fx - radial * ca;
                fz = fz - radial * sa;
            }
            // −W's explicit part: −c_bit·(s·V − ṡ·W₀·g) − s·W₀·ξ̄; with the split's +s·W₀ the
            // nominal cancels (c_bit·V = W₀).
            let explicit_weight = c_bit * (s * t.feed - s_dot * w0 * t.axial_green[bit])
                + s * w0 * xi_sum * inv_picks;
            self.f_axial[k] = self.f_axial[k] - explicit_weight;
            self.f_torsion[k] = self.f_torsion[k] - torque;
            self.f_x[wb * lanes + l] = self.f_x[wb * lanes + l] + fx;
            self.f_z[wb * lanes + l] = self.f_z[wb * lanes + l] + fz;
        }
    }

    /// Accumulates the observables of step n+1 (`count` = steps observed so far, this one too).
    fn observe(&mut self, d: &DriveState, count: f64) {
        let t = self.tables;
        let lanes = self.lanes;
        let points = t.measure.len();
        let g = points * slot::PER_POINT;
        let count = R::of(count);
        let s_dot = r::<R>(d.s_dot);
        let x_now = &self.lateral_x.h[0];
        let z_now = &self.lateral_z.h[0];
        // Anywhere on the rod, node by node over all lanes (unit stride; the same order per
        // lane as the WGSL's loop): the largest radius and penetration, and the sums of the
        // axial friction against the feed and of the normal forces.
        {
            let [any, pen, friction, normal] = &mut self.rod_sums;
            for l in 0..lanes {
                any[l] = self.acc[(g + slot::RADIUS_ANY_MAX) * lanes + l];
                pen[l] = self.acc[(g + slot::PENETRATION_MAX) * lanes + l];
                friction[l] = R::zero();
                normal[l] = R::zero();
            }
            for i in 0..t.cells {
                let (w, row) = (2 * i * lanes, i * lanes);
                let x = &x_now[w..w + lanes];
                let z = &z_now[w..w + lanes];
                let p = &self.penetration[row..row + lanes];
                let fa = &self.axial_friction[row..row + lanes];
                let fn_ = &self.normal[row..row + lanes];
                for l in 0..lanes {
                    any[l] = any[l].max((x[l] * x[l] + z[l] * z[l]).sqrt());
                    pen[l] = pen[l].max(p[l]);
                    friction[l] = friction[l] - fa[l];
                    normal[l] = normal[l] + fn_[l];
                }
            }
        }
        for l in 0..lanes {
            if self.lane_diverged(l) {
                continue;
            }
            let ip = &self.params[l];
            let w0 = R::of(ip.bit_weight_n as f64);
            let a = |slot: usize| slot * lanes + l;
            for (p, m) in t.measure.iter().enumerate() {
                let (i0, i1) = (2 * m.node * lanes + l, 2 * (m.node + 1) * lanes + l);
                let wt = R::of(m.weight);
                let lerp = |v: &[R]| v[i0] + wt * (v[i1] - v[i0]);
                let x = lerp(x_now);
                let dz = lerp(z_now);
                let radius = (x * x + dz * dz).sqrt();
                let base = p * slot::PER_POINT;
                let acc = &mut self.acc;
                acc[a(base + slot::RADIUS_MAX)] = acc[a(base + slot::RADIUS_MAX)].max(radius);
                let mean = acc[a(base + slot::RADIUS_MEAN)];
                let delta = radius - mean;
                let mean_new = mean + delta / count;
                acc[a(base + slot::RADIUS_MEAN)] = mean_new;
                acc[a(base + slot::RADIUS_M2)] =
                    acc[a(base + slot::RADIUS_M2)] + delta * (radius - mean_new);
                // Axial vibration velocity: the physical speed less the nominal feed.
                let (j0, j1) = (m.node * lanes + l, (m.node + 1) * lanes + l);
                let g0 = t.axial_green[m.node];
                let g1 = t.axial_green[m.node + 1];
                let v0 = self.v_axial_new[j0] - s_dot * w0 * g0;
                let v1 = self.v_axial_new[j1] - s_dot * w0 * g1;
                let v = v0 + wt * (v1 - v0);
                acc[a(base + slot::AXIAL_PEAK)] = acc[a(base + slot::AXIAL_PEAK)].max(v.abs());
                // Zero crossings of the vibration velocity (its mean is zero: see
                // PointObservables::axial_frequency_hz).
                let last = acc[a(base + slot::AXIAL_LAST)];
                if count > R::one() && v * last < R::zero() {
                    acc[a(base + slot::AXIAL_CROSSINGS)] =
                        acc[a(base + slot::AXIAL_CROSSINGS)] + R::one();
                }
                acc[a(base + slot::AXIAL_LAST)] = v;
                let fn_ = self.normal[m.nearest * lanes + l];
                let touching = fn_ > R::zero();
                let was = acc[a(base + slot::IN_CONTACT)] > R::zero();
                // The first observed step sets the contact state without counting: a node
                // resting on the wall when observation starts has not hit it.
                if touching && !was && count > R::one() {
                    acc[a(base + slot::IMPACTS)] = acc[a(base + slot::IMPACTS)] + R::one();
                }
                if touching {
                    acc[a(base + slot::CONTACT_STEPS)] =
                        acc[a(base + slot::CONTACT_STEPS)] + R::one();
                }
                acc[a(base + slot::IN_CONTACT)] = if touching { R::one() } else { R::zero() };
                acc[a(base + slot::NORMAL_PEAK)] = acc[a(base + slot::NORMAL_PEAK)].max(fn_);
            }
            let [any, pen, friction, normal] = [0, 1, 2, 3].map(|r| self.rod_sums[r][l]);
            self.acc[a(g + slot::RADIUS_ANY_MAX)] = any;
            self.acc[a(g + slot::PENETRATION_MAX)] = pen;
            // Bit speed ratio ω_bit/Ω.
            let t0 = R::of(ip.bit_torque_n_m as f64);
            let bit = t.nodes - 1;
            let omega_bit = r::<R>(d.s) * t.omega - s_dot * t0 * t.torsion_green[bit]
                + self.v_torsion_new[bit * lanes + l];
            let ratio = omega_bit / t.omega;
            let mean = self.acc[a(g + slot::SPEED_MEAN)];
            let delta = ratio - mean;
            let mean_new = mean + delta / count;
            self.acc[a(g + slot::SPEED_MEAN)] = mean_new;
            self.acc[a(g + slot::SPEED_M2)] =
                self.acc[a(g + slot::SPEED_M2)] + delta * (ratio - mean_new);
            self.acc[a(g + slot::SPEED_MIN)] = self.acc[a(g + slot::SPEED_MIN)].min(ratio);
            if self.bouncing[l] {
                self.acc[a(g + slot::BOUNCE_STEPS)] =
                    self.acc[a(g + slot::BOUNCE_STEPS)] + R::one();
            }
            for (slot, x) in [
                (g + slot::FRICTION_MEAN, friction),
                (g + slot::NORMAL_SUM_MEAN, normal),
            ] {
                let mean = self.acc[a(slot)];
                self.acc[a(slot)] = mean + (x - mean) / count;
            }
        }
    }

    /// The observables of every lane so far.
    pub fn observables(&self) -> Vec<Observables> {
        let t = self.tables;
        let points = t.measure.len();
        let observed = self.step.saturating_sub(t.settle_steps);
        let n_slots = observe::slots(points);
        (0..self.lanes)
            .map(|l| {
                let acc: Vec<f64> = (0..n_slots)
                    .map(|s| self.acc[s * self.lanes + l].f64())
                    .collect();
                observe::finish(&acc, points, observed, t.params.dt_s)
            })
            .collect()
    }

    /// Lane `l`'s current lateral position of rod node i relative to its static position.
    pub fn lateral_offset(&self, l: usize, node: usize) -> (f64, f64) {
        let k = 2 * node * self.lanes + l;
        (self.lateral_x.h[0][k].f64(), self.lateral_z.h[0][k].f64())
    }

    /// Absolute lateral position (x, z) of rod node i.
    pub fn lateral_position(&self, l: usize, node: usize) -> (f64, f64) {
        let k = 2 * node * self.lanes + l;
        (
            self.lateral_x.h[0][k].f64(),
            (self.static_lateral[k] + self.lateral_z.h[0][k]).f64(),
        )
    }

    /// Lane 0's state now, as `timeseries.csv` samples it (the WGSL `record_sample`).
    pub fn sample(&self) -> Sample {
        let t = self.tables;
        let points = t
            .measure
            .iter()
            .map(|m| {
                let w = m.weight;
                let lerp =
                    |a: (f64, f64), c: (f64, f64)| (a.0 + w * (c.0 - a.0), a.1 + w * (c.1 - a.1));
                let (x, z) = lerp(
                    self.lateral_position(0, m.node),
                    self.lateral_position(0, m.node + 1),
                );
                let (dx, dz) = lerp(
                    self.lateral_offset(0, m.node),
                    self.lateral_offset(0, m.node + 1),
                );
                let v0 = self.axial_velocity(0, m.node);
                let v1 = self.axial_velocity(0, m.node + 1);
                [x, z, (dx * dx + dz * dz).sqrt(), v0 + w * (v1 - v0)]
            })
            .collect();
        Sample {
            time_s: self.step as f64 * t.params.dt_s,
            points,
            bit_speed_ratio: self.bit_speed_ratio(0),
        }
    }

    /// Axial vibration velocity (physical less nominal feed) at node i, at the last step.
    pub fn axial_velocity(&self, l: usize, node: usize) -> f64 {
        let d = self.tables.drive(self.step);
        let w0 = self.params[l].bit_weight_n as f64;
        self.v_axial_new[node * self.lanes + l].f64()
            - d.s_dot * w0 * self.tables.axial_green[node].f64()
    }

    /// The bit's angular speed over Ω at the last step.
    pub fn bit_speed_ratio(&self, l: usize) -> f64 {
        let t = self.tables;
        let d = t.drive(self.step);
        let t0 = self.params[l].bit_torque_n_m as f64;
        let bit = t.nodes - 1;
        (d.s * t.omega.f64() - d.s_dot * t0 * t.torsion_green[bit].f64()
            + self.v_torsion_new[bit * self.lanes + l].f64())
            / t.omega.f64()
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
    integ: crate::integrate::scheme::Integrator,
    dt: R,
}

/// `base_forces` on one node's row; its own function for the reason `contact_row` gives.
#[inline(never)]
fn base_row<R: Real>(
    c: &BaseInputs<R>,
    f_t: &mut [R],
    f_a: &mut [R],
    omega_pred: &mut [R],
    speed_pred: &mut [R],
) {
    let [s, s_dot, s_ddot] = c.drive;
    let (jt, ma, gt, ga) = (c.jt, c.ma, c.gt, c.ga);
    let (ta, tb, tc) = c.torsion;
    let (aa, ab, ac) = c.axial;
    for l in 0..f_t.len() {
        let (t0, w0) = (c.t0s[l], c.w0s[l]);
        let mut ft = -jt * c.omega * s_dot + s_ddot * t0 * jt * gt;
        let mut fa = -ma * c.feed * s_dot + s_ddot * w0 * ma * ga;
        if c.at_bit {
            ft = ft + (s + s_dot * c.damping) * t0;
            fa = fa + (s + s_dot * c.damping) * w0;
        }
        f_t[l] = ft;
        f_a[l] = fa;
        // Physical speeds at the predicted state, for friction and the bit law.
        let (_, qt) = predict_values(ta[l], tb[l], tc[l], c.integ, c.dt);
        let (_, qa) = predict_values(aa[l], ab[l], ac[l], c.integ, c.dt);
        omega_pred[l] = s * c.omega - s_dot * t0 * gt + qt;
        speed_pred[l] = s * c.feed - s_dot * w0 * ga + qa;
    }
}

/// One node's row of everything the contact pass reads, all lanes.
struct ContactInputs<'a, R> {
    /// The lateral x and z history rows of the node's w DOF.
    x: [&'a [R]; 3],
    z: [&'a [R]; 3],
    z_static: &'a [R],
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
    integ: crate::integrate::scheme::Integrator,
    dt: R,
    vreg2: R,
    tiny: R,
}

/// The gap element on one node's row, every lane. A function of its own so that each output is
/// a `&mut` parameter: LLVM then knows they alias nothing and vectorises the loop without runtime
/// overlap checks (inline, with seven output streams, it gave up: 1.5e6 against 2.2e6
/// instance-steps/s).
#[allow(clippy::too_many_arguments)]
#[inline(never)]
fn contact_row<R: Real>(
    c: &ContactInputs<R>,
    f_x: &mut [R],
    f_z: &mut [R],
    f_t: &mut [R],
    f_a: &mut [R],
    normal: &mut [R],
    friction_out: &mut [R],
    penetration: &mut [R],
    worst_penetration: &mut [R],
) {
    let lanes = f_x.len();
    let (integ, dt) = (c.integ, c.dt);
    for l in 0..lanes {
        let (x, vx) = predict_values(c.x[0][l], c.x[1][l], c.x[2][l], integ, dt);
        let (dz, vz) = predict_values(c.z[0][l], c.z[1][l], c.z[2][l], integ, dt);
        let z = c.z_static[l] + dz;
        let (clr, kw, cw) = (c.clearance[l], c.stiffness[l], c.damping[l]);
        let (mu, mu_axial, radius) = (c.friction[l], c.axial_friction[l], c.radius[l]);
        let rr = (x * x + z * z).sqrt();
        let e = rr - clr;
        let nx = x / rr.max(c.tiny);
        let nz = z / rr.max(c.tiny);
        let e_dot = vx * nx + vz * nz;
        let pushed = (kw * e.min(c.yields[l]) + cw * e_dot).max(R::zero());
        let fn_ = if e > R::zero() { pushed } else { R::zero() };
        // One slip velocity (circumferential and axial) sets the friction's direction, so a
        // turning rod's axial friction is small.
        let slip = c.omega[l] * radius + (vx * nz - vz * nx);
        let va = c.speed[l];
        let inv_slip = R::one() / (slip * slip + va * va + c.vreg2).sqrt();
        let ft = -mu * fn_ * slip * inv_slip;
        let fa = -mu_axial * fn_ * va * inv_slip;
        // The static reaction balanced gravity; only the change acts on the offset.
        f_x[l] = f_x[l] - fn_ * nx + ft * nz;
        f_z[l] = f_z[l] - c.reaction[l] - fn_ * nz - ft * nx;
        f_t[l] = f_t[l] + ft * radius;
        f_a[l] = f_a[l] + fa;
        normal[l] = fn_;
        friction_out[l] = fa;
        penetration[l] = e;
        // The running maximum carries a NaN or ∞ once seen (as the WGSL's).
        let w = worst_penetration[l];
        worst_penetration[l] = if e > w || !e.is_finite() { e } else { w };
    }
}

/// Per node and lane, what the contact pass reads (see `Batch::contact`).
struct ContactRows<R> {
    clearance: Vec<R>,
    stiffness: Vec<R>,
    damping: Vec<R>,
    friction: Vec<R>,
    axial_friction: Vec<R>,
    radius: Vec<R>,
    yield_m: Vec<R>,
}

impl<R: Real> ContactRows<R> {
    fn new(tables: &Tables<R>, params: &[InstanceParams]) -> Self {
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
        for i in 0..tables.cells {
            for ip in params {
                let stab = ip.is_stabilizer(i);
                let (clr, kw, cw, mu, mu_axial, radius) = if stab {
                    (
                        ip.stabilizer_clearance_m,
                        ip.stabilizer_stiffness_n_per_m,
                        ip.stabilizer_damping_n_s_per_m,
                        ip.stabilizer_friction,
                        ip.stabilizer_friction,
                        tables.stabilizer_radius,
                    )
                } else {
                    (
                        ip.wall_clearance_m,
                        ip.wall_stiffness_n_per_m,
                        ip.wall_damping_n_s_per_m,
                        ip.wall_friction,
                        ip.axial_friction,
                        tables.rod_radius,
                    )
                };
                let f = |v: f32| R::of(v as f64);
                rows.clearance.push(f(clr));
                rows.stiffness.push(f(kw));
                rows.damping.push(f(cw));
                rows.friction.push(f(mu));
                rows.axial_friction.push(f(mu_axial));
                rows.radius.push(radius);
            }
        }
        rows
    }
}
