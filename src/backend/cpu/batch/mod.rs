//! The step: one time step of a batch of instances of one rod, lane-major (structure of arrays)
//! so that every inner loop runs over instances and vectorises. `shaders/step.wgsl` mirrors it
//! function for function with one invocation per instance.
//!
//! State kept relative to the nominal motion: torsion φ = θ − Ω∫s, axial u = y − V∫s, and both
//! further split as s(t)·q_qs + q̂ where q_qs = K⁻¹·F_nominal is the quasi-static response to the
//! nominal bit load; the state holds q̂, which stays small, so f32 keeps its digits. Lateral and
//! axial states are likewise offsets from the static equilibrium under gravity, whose forces
//! (gravity against the static wall reaction) cancel exactly and so never enter the step.

mod bit;
mod contact;
mod forces;
pub(crate) mod friction_correction;
mod geometric;
mod observation;

pub use contact::{contact_surface, Surface};

use crate::integrate::scheme::Integrator;
use crate::integrate::system::{
    integrate_system, ForceRows, History, LaneDampers, Scheme, StepOutputs,
};
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::model::rock_surface::RockRows;
use crate::observe::{self, slot};
use crate::real::Real;
use crate::setup::perturbation::{knot_normal, ou_step};
use crate::setup::tables::Tables;
use crate::setup::InitialState;
use contact::ContactRows;
use friction_correction::SLOPE_ROWS;

/// The passes of `Batch::step`, in their order (`Batch::step_marking`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pass {
    /// The perturbation knots.
    Perturbations,
    /// Gravity, the nominal motion's inertia and the predicted speeds.
    Base,
    /// The gap element at every rod node.
    Contact,
    /// The axial load's geometric stiffness (nothing where it is off).
    Geometric,
    /// The bit's cutting law and pick loads.
    Bit,
    /// The torsional and axial chains' sweeps.
    Chains,
    /// The two lateral planes' sweeps.
    Lateral,
    /// The friction's implicit correction after the solves (nothing where no node is stiff).
    FrictionCorrection,
    /// The divergence check.
    Divergence,
    /// The observation's accumulators.
    Observation,
}

impl Pass {
    /// Every pass, in step order.
    pub const ALL: [Pass; 10] = [
        Pass::Perturbations,
        Pass::Base,
        Pass::Contact,
        Pass::Geometric,
        Pass::Bit,
        Pass::Chains,
        Pass::Lateral,
        Pass::FrictionCorrection,
        Pass::Divergence,
        Pass::Observation,
    ];
}

/// A batch of `lanes` instances of one rod.
pub struct Batch<'t, R> {
    pub tables: &'t Tables<R>,
    pub lanes: usize,
    pub params: Vec<InstanceParams>,
    /// Static lateral z-plane state per lane (all lateral DOFs, the w rows from the hole's
    /// centre), the vibration radius's origin.
    pub static_lateral: Vec<R>,
    /// The wall's static reaction (z) at each rod node per lane, which balanced gravity there.
    pub static_reaction: Vec<R>,
    /// Each rod node's static x offset from the hole's centre, and the wall's reaction (x).
    pub static_offset_x: Vec<R>,
    pub static_reaction_x: Vec<R>,
    /// The static deflection from the design line (x plane's 2n rows, then z's), which the
    /// geometric stiffness bends with the vibration's.
    pub static_shape: Vec<R>,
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
    /// The forward sweep's pivoted rows, which the backward sweep finishes.
    pivoted: Vec<R>,
    /// Physical angular and axial speeds at the predicted state, per node.
    omega_pred: Vec<R>,
    axial_speed_pred: Vec<R>,
    /// Normal force per rod node from this step's contact pass.
    normal: Vec<R>,
    /// Per lane: the largest penetration of this step's contact pass (NaN-carrying), for
    /// `check_divergence` and the rod-wide maximum.
    worst_penetration: Vec<R>,
    bouncing: Vec<bool>,
    /// Axial friction force per rod node from this step's contact pass.
    axial_friction: Vec<R>,
    /// The friction's implicit slopes per rod node (torsion, axial: `LaneDampers::diagonal`);
    /// the bit's row stays zero (no wall there). Unused where the friction is explicit.
    friction_damping: [Vec<R>; 2],
    /// The friction's linearisation per rod node (`SlopeRow`), for `friction_correction`;
    /// unused where the friction is explicit.
    friction_slope: [Vec<R>; SLOPE_ROWS],
    /// This step's increments of the lateral planes (x, z), the torsion and the axial chain,
    /// where the friction is implicit under Newmark (Houbolt's history keeps them): the slips'
    /// changes from the predicted are β times theirs.
    lateral_increments: [Vec<R>; 2],
    torsion_increments: Vec<R>,
    axial_increments: Vec<R>,
    /// Whether this step's contact pass found a stiff friction slope (`STIFF_SLOPE`) anywhere.
    any_stiff: bool,
    /// Per block of `BLOCK` lanes, whether it holds a stiff node this step (the correction's
    /// scratch).
    stiff_block: Vec<bool>,
    /// The friction correction's scratch: the lateral force per node (x, z), and the torsion's
    /// moment and the axial force per node, solved in place into their increments.
    lateral_correction: [Vec<R>; 2],
    chain_correction: [Vec<R>; 2],
    /// The per-lane sweeps' inverse pivots.
    inv_pivot: Vec<R>,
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
    /// Per lane: the nominal bit torque T₀ and weight W₀, and the wear flats' W_f and T_f
    /// within them.
    bit_torque: Vec<R>,
    bit_weight: Vec<R>,
    bit_contact: [Vec<R>; 2],
    /// Per lane: the rock profile the cutters leave (`depth_of_cut`; empty otherwise).
    pub rock: RockRows<R>,
    /// Per lane: this step's fraction of the way between perturbation knots (`bit_forces`).
    knot_fraction: Vec<R>,
    /// Velocities at n+1 (for observation), per node; the lateral ones nothing reads.
    v_axial_new: Vec<R>,
    v_torsion_new: Vec<R>,
}

#[inline(always)]
fn r<R: Real>(x: f64) -> R {
    R::of(x)
}

/// Whether the solves copy out their increments for the friction's correction: where it is
/// implicit under Newmark (Houbolt's rotated history keeps them).
fn keeps_increments<R>(t: &Tables<R>) -> bool {
    t.implicit_friction && t.integrator == Integrator::Newmark
}

impl<'t, R: Real> Batch<'t, R> {
    /// A batch at rest in static equilibrium under gravity, in straight holes.
    pub fn new(tables: &'t Tables<R>, params: Vec<InstanceParams>) -> Self {
        Self::in_holes(tables, params, &[])
    }

    /// A batch at rest in static equilibrium under gravity, lane l in `holes[l]` (straight
    /// where `holes` is shorter).
    pub fn in_holes(
        tables: &'t Tables<R>,
        params: Vec<InstanceParams>,
        holes: &[HoleShape],
    ) -> Self {
        let lanes = params.len();
        let n = tables.nodes;
        let InitialState {
            static_lateral,
            static_reaction,
            static_offset_x,
            static_reaction_x,
            static_shape,
            xi_prev,
            xi_next,
            acc,
            bit_damping,
            axial_last_inv,
            rock_surface,
            rock_turns,
            rock_bit_turn,
            rock_bit_angle,
            rock_bit_level,
            rock_pending,
            torsion_history,
            axial_history,
        } = InitialState::in_holes(tables, &params, holes);
        let zeros = |k: usize| vec![R::zero(); k * lanes];
        let keep_increments = keeps_increments(tables);
        let contact = ContactRows::new(tables, &params);
        let bit_torque = params
            .iter()
            .map(|ip| R::of(ip.bit_torque_n_m as f64))
            .collect();
        let bit_weight = params
            .iter()
            .map(|ip| R::of(ip.bit_weight_n as f64))
            .collect();
        let bit_contact = [
            params
                .iter()
                .map(|ip| R::of(ip.bit_contact_weight_n as f64))
                .collect(),
            params
                .iter()
                .map(|ip| R::of(ip.bit_contact_torque_n_m as f64))
                .collect(),
        ];
        Batch {
            tables,
            lanes,
            torsion: History { h: torsion_history },
            axial: History { h: axial_history },
            lateral_x: History::at_rest(zeros(2 * n), tables.integrator),
            lateral_z: History::at_rest(zeros(2 * n), tables.integrator),
            static_lateral,
            static_reaction,
            static_offset_x,
            static_reaction_x,
            static_shape,
            params,
            xi_prev,
            xi_next,
            acc,
            step: 0,
            f_torsion: zeros(n),
            f_axial: zeros(n),
            // Every lateral DOF's row: the geometric stiffness loads the rotations too (without
            // it their rows stay zero, the same sums as having none).
            f_x: zeros(2 * n),
            f_z: zeros(2 * n),
            pivoted: zeros(2 * n),
            omega_pred: zeros(n),
            axial_speed_pred: zeros(n),
            normal: zeros(n),
            worst_penetration: vec![R::zero(); lanes],
            bouncing: vec![false; lanes],
            axial_friction: zeros(n),
            friction_damping: [zeros(n), zeros(n)],
            friction_slope: std::array::from_fn(|_| zeros(n)),
            lateral_increments: std::array::from_fn(|_| {
                if keep_increments {
                    zeros(2 * n)
                } else {
                    vec![]
                }
            }),
            torsion_increments: if keep_increments { zeros(n) } else { vec![] },
            axial_increments: if keep_increments { zeros(n) } else { vec![] },
            any_stiff: false,
            stiff_block: Vec::new(),
            lateral_correction: [zeros(n), zeros(n)],
            chain_correction: [zeros(n), zeros(n)],
            inv_pivot: zeros(n),
            rod_sums: std::array::from_fn(|_| vec![R::zero(); lanes]),
            bit_damping,
            axial_last_inv,
            contact,
            bit_torque,
            bit_weight,
            bit_contact,
            rock: RockRows {
                surface: rock_surface,
                turns: rock_turns,
                bit_turn: rock_bit_turn,
                bit_angle: rock_bit_angle,
                bit_level: rock_bit_level,
                pending: rock_pending,
            },
            knot_fraction: vec![R::zero(); lanes],
            v_axial_new: zeros(n),
            v_torsion_new: zeros(n),
        }
    }

    /// Advances every lane by one step, t[n] → t[n+1].
    pub fn step(&mut self) {
        self.step_marking(&mut |_| {});
    }

    /// `step`, calling `done` as each pass ends (a profile's timer; `step` passes one that does
    /// nothing, which compiles away).
    #[inline(always)]
    pub fn step_marking(&mut self, done: &mut impl FnMut(Pass)) {
        let target = self.step + 1;
        let drive = self.tables.drive(target);
        self.advance_perturbations(target);
        done(Pass::Perturbations);
        self.base_forces(&drive);
        done(Pass::Base);
        self.contact_forces();
        done(Pass::Contact);
        self.geometric_forces(&drive);
        done(Pass::Geometric);
        self.bit_forces(&drive);
        done(Pass::Bit);
        let t = self.tables;
        let lanes = self.lanes;
        let scheme = Scheme {
            integrator: t.integrator,
            dt: t.dt,
            damping: t.damping,
        };
        let face = Some((&self.bit_damping[..], &self.axial_last_inv[..]));
        let [damping_t, damping_a] = &self.friction_damping;
        let implicit = t.implicit_friction;
        let keep_increments = keeps_increments(t);
        integrate_system(
            &mut self.torsion,
            &t.torsion,
            ForceRows {
                rows: &self.f_torsion,
                every: 1,
            },
            &mut self.pivoted,
            StepOutputs {
                velocity: Some(&mut self.v_torsion_new),
                increments: keep_increments.then_some(&mut self.torsion_increments[..]),
            },
            None,
            implicit.then_some(LaneDampers {
                diagonal: damping_t,
                inv_pivot: &mut self.inv_pivot,
            }),
            scheme,
            lanes,
        );
        integrate_system(
            &mut self.axial,
            &t.axial,
            ForceRows {
                rows: &self.f_axial,
                every: 1,
            },
            &mut self.pivoted,
            StepOutputs {
                velocity: Some(&mut self.v_axial_new),
                increments: keep_increments.then_some(&mut self.axial_increments[..]),
            },
            face,
            implicit.then_some(LaneDampers {
                diagonal: damping_a,
                inv_pivot: &mut self.inv_pivot,
            }),
            scheme,
            lanes,
        );
        done(Pass::Chains);
        // The two lateral planes share the beam's tables.
        let [inc_x, inc_z] = &mut self.lateral_increments;
        for (plane, force, increments) in [
            (&mut self.lateral_x, &self.f_x, inc_x),
            (&mut self.lateral_z, &self.f_z, inc_z),
        ] {
            integrate_system(
                plane,
                &t.lateral,
                ForceRows {
                    rows: force,
                    every: 1,
                },
                &mut self.pivoted,
                StepOutputs {
                    velocity: None,
                    increments: keep_increments.then_some(&mut increments[..]),
                },
                None,
                None,
                scheme,
                lanes,
            );
        }
        done(Pass::Lateral);
        if implicit {
            self.friction_correction(scheme);
        }
        done(Pass::FrictionCorrection);
        self.step = target;
        self.check_divergence(target);
        done(Pass::Divergence);
        if target > t.settle_steps {
            self.observe(&drive, (target - t.settle_steps) as f64);
        }
        done(Pass::Observation);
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
}
