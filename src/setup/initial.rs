//! A batch's initial state, the same for both backends: the static equilibrium, the
//! perturbations' first knots, the accumulators' start values, the bit's damper terms and the
//! schemes' history at rest. The CPU batch starts from it; the GPU backend uploads it.

use rayon::prelude::*;

use crate::integrate::scheme::Integrator;
use crate::model::hole::HoleShape;
use crate::model::instance::InstanceParams;
use crate::model::params::BitLaw;
use crate::model::rock_surface::{steady_profile, RockRows};
use crate::model::statics;
use crate::observe;
use crate::real::Real;
use crate::setup::perturbation::{knot_normal, ou_step};
use crate::setup::tables::Tables;

/// Everything of a batch's initial state that is not zero, lane-major: the static equilibrium,
/// the perturbations' first knots, the accumulators' start values and the bit's damper terms.
/// The GPU backend uploads the same vectors.
pub struct InitialState<R> {
    /// The static equilibrium's z plane (every lateral DOF), its w rows relative to the hole's
    /// centre (a straight hole's centre is 0).
    pub static_lateral: Vec<R>,
    /// The wall's static reaction on each rod node, z.
    pub static_reaction: Vec<R>,
    /// The static x offset of each rod node from the hole's centre, and the wall's reaction.
    pub static_offset_x: Vec<R>,
    pub static_reaction_x: Vec<R>,
    /// The static deflection from the straight design line, every lateral DOF, the x plane's
    /// 2n rows then the z plane's: what the axial compression's geometric stiffness bends.
    pub static_shape: Vec<R>,
    pub xi_prev: Vec<R>,
    pub xi_next: Vec<R>,
    pub acc: Vec<R>,
    pub bit_damping: Vec<R>,
    pub axial_last_inv: Vec<R>,
    /// The rock profile a steadily cutting bit has left (`depth_of_cut` only, else empty):
    /// per bin and lane its surface E_b and turn T_b, and per lane the bit's turn (0) and angle
    /// in bins (`model::rock_surface`).
    pub rock_surface: Vec<R>,
    pub rock_turns: Vec<R>,
    pub rock_bit_turn: Vec<R>,
    pub rock_bit_angle: Vec<R>,
    pub rock_bit_level: Vec<R>,
    /// Per pick and lane its pending crossing [bin, E, T] (`RockRows::pending`).
    pub rock_pending: Vec<R>,
    /// The torsion and axial history slots (n rows each): at rest, with the acceleration that
    /// the spin-up's forcing gives at t = 0 (see `consistent_history`).
    pub torsion_history: [Vec<R>; 3],
    pub axial_history: [Vec<R>; 3],
}

/// History slots of a system at rest at t = 0 with acceleration `a0` (lane-major): Houbolt's
/// (u, Δ[0], Δ[−1]) from the parabola u(t) = ½·a0·t² through t = −Δt and −2Δt, Newmark's
/// (u, v, a) = (0, 0, a0). Starting the split state this way, rather than with zero past
/// increments, keeps a spin-up's jump in s̈ at t = 0 from giving Houbolt a forcing step and
/// the chains a lasting velocity kick of about a0·Δt/2.
fn consistent_history<R: Real>(a0: &[f64], integrator: Integrator, dt: f64) -> [Vec<R>; 3] {
    let of = |k: f64| a0.iter().map(|&a| R::of(k * a)).collect::<Vec<R>>();
    match integrator {
        Integrator::Houbolt => [of(0.0), of(-0.5 * dt * dt), of(-1.5 * dt * dt)],
        Integrator::Newmark => [of(0.0), of(0.0), of(1.0)],
    }
}

/// Each lane's rock profile at t = 0 (`rock_surface::steady_profile`): the bit at its static
/// twist and compression, the drive at s(0), the history at rest (q̂ = 0).
fn initial_profile<R: Real>(tables: &Tables<R>, params: &[InstanceParams]) -> RockRows<R> {
    let p = &tables.params;
    if tables.bit_law != BitLaw::DepthOfCut {
        return RockRows {
            surface: vec![],
            turns: vec![],
            bit_turn: vec![],
            bit_angle: vec![],
            bit_level: vec![],
            pending: vec![],
        };
    }
    let lanes = params.len();
    let bins = tables.profile_bins;
    let bit = tables.nodes - 1;
    let d = tables.drive(0);
    let advance = std::f64::consts::TAU * p.feed_m_s() / p.omega_rad_s();
    let offsets: Vec<f64> = tables.pick_bins.iter().map(|b| b.f64()).collect();
    let mut rows = RockRows {
        surface: vec![R::zero(); bins * lanes],
        turns: vec![R::zero(); bins * lanes],
        bit_turn: vec![R::zero(); lanes],
        bit_angle: vec![R::zero(); lanes],
        bit_level: vec![R::zero(); lanes],
        pending: vec![R::zero(); 3 * offsets.len() * lanes],
    };
    for (l, ip) in params.iter().enumerate() {
        let twist = -d.s * ip.bit_torque_n_m as f64 * tables.torsion_green[bit].f64();
        let offset = -d.s * ip.bit_weight_n as f64 * tables.axial_green[bit].f64();
        let w0 = offset - p.feed_m_s() / p.omega_rad_s() * twist;
        let angle0 =
            ((d.phase + twist) * bins as f64 / std::f64::consts::TAU).rem_euclid(bins as f64);
        let profile = steady_profile(bins as u32, angle0, w0, d.s, &offsets, advance);
        for (b, (e, turn)) in profile.bins.into_iter().enumerate() {
            rows.surface[b * lanes + l] = R::of(e);
            rows.turns[b * lanes + l] = R::of(turn);
        }
        for (j, pending) in profile.pending.iter().enumerate() {
            for (k, &v) in pending.iter().enumerate() {
                rows.pending[(3 * j + k) * lanes + l] = R::of(v);
            }
        }
        rows.bit_angle[l] = R::of(angle0);
        rows.bit_level[l] = R::of(advance / bins as f64 * angle0 + w0);
    }
    rows
}

impl<R: Real> InitialState<R> {
    /// The batch `params` in straight holes.
    pub fn new(tables: &Tables<R>, params: &[InstanceParams]) -> Self {
        Self::in_holes(tables, params, &[])
    }

    /// The batch `params`, lane l in `holes[l]` (straight where `holes` is shorter).
    pub fn in_holes(tables: &Tables<R>, params: &[InstanceParams], holes: &[HoleShape]) -> Self {
        let lanes = params.len();
        let n = tables.nodes;
        let p = &tables.params;
        let lane_major = |cols: &[Vec<f64>], len: usize| {
            let mut out = vec![R::zero(); len * lanes];
            for (l, col) in cols.iter().enumerate() {
                for (i, &v) in col.iter().enumerate() {
                    out[i * lanes + l] = R::of(v);
                }
            }
            out
        };
        // The equilibrium depends on the wall, the stabilizers and the hole, not on the seed:
        // solve it once per distinct instance (grid sweeps and benchmarks repeat them).
        let straight = HoleShape::straight(n);
        let hole_of = |l: usize| holes.get(l).unwrap_or(&straight);
        let key = |l: usize| {
            let mut k = params[l];
            (k.seed_lo, k.seed_hi, k.instance) = (0, 0, 0);
            let mut bytes = bytemuck::bytes_of(&k).to_vec();
            // A lane without a hole of its own is in the straight one: its key is its params.
            if let Some(hole) = holes.get(l) {
                for v in hole.x_m.iter().chain(&hole.z_m) {
                    bytes.extend_from_slice(&v.to_le_bytes());
                }
            }
            bytes
        };
        let mut distinct: std::collections::HashMap<Vec<u8>, usize> = Default::default();
        let mut firsts = vec![];
        let which: Vec<usize> = (0..lanes)
            .map(|l| {
                *distinct.entry(key(l)).or_insert_with(|| {
                    firsts.push(l);
                    firsts.len() - 1
                })
            })
            .collect();
        let solved: Vec<statics::Equilibrium> = firsts
            .par_iter()
            .map(|&l| statics::lateral_equilibrium(p, &tables.rod, &params[l], hole_of(l)))
            .collect();
        let cells = n - 1;
        // The contact reads each node's static offset from the hole's centre, and the wall's
        // static reaction there (which the dynamic part does not feel again).
        let mut offset_z = vec![];
        let mut offset_x = vec![];
        let mut reaction_z = vec![];
        let mut reaction_x = vec![];
        let mut shape = vec![];
        for (l, &k) in which.iter().enumerate() {
            let (eq, hole) = (&solved[k], hole_of(l));
            shape.push(eq.x.iter().chain(&eq.z).copied().collect::<Vec<f64>>());
            let mut z = eq.z.clone();
            for (i, c) in hole.z_m.iter().enumerate() {
                z[2 * i] -= c;
            }
            offset_z.push(z);
            offset_x.push((0..cells).map(|i| eq.x[2 * i] - hole.x_m[i]).collect());
            let reactions: Vec<(f64, f64)> = (0..cells)
                .map(|i| statics::wall_reaction(&params[l], i, eq, hole))
                .collect();
            reaction_x.push(reactions.iter().map(|r| r.0).collect());
            reaction_z.push(reactions.iter().map(|r| r.1).collect());
        }
        let picks = tables.pick_radius.len();
        let mut xi_prev = vec![R::zero(); picks * lanes];
        let mut xi_next = vec![R::zero(); picks * lanes];
        for (l, ip) in params.iter().enumerate() {
            for j in 0..picks {
                // Stationary start: ξ(0) ~ N(0, σ²), then one OU step to the first knot.
                let x0 = ip.perturbation_std * knot_normal(ip, j, 0);
                xi_prev[j * lanes + l] = R::of(x0 as f64);
                xi_next[j * lanes + l] = R::of(ou_step(ip, x0, knot_normal(ip, j, 1)) as f64);
            }
        }
        let init = observe::initial_slots(tables.measure.len());
        let mut acc = vec![R::zero(); init.len() * lanes];
        for (s, &v) in init.iter().enumerate() {
            for l in 0..lanes {
                acc[s * lanes + l] = R::of(v);
            }
        }
        let a = &tables.axial;
        // The split state's acceleration at t = 0 (at rest, s = ṡ = 0): M⁻¹ of base_row's
        // s̈·T₀·J·g (torsion) and s̈·W₀·m·g (axial), i.e. s̈(0)·T₀·g and s̈(0)·W₀·g per node.
        let s_ddot0 = tables.drive(0).s_ddot;
        let mut a0_torsion = vec![0.0; n * lanes];
        let mut a0_axial = vec![0.0; n * lanes];
        for (l, ip) in params.iter().enumerate() {
            for i in 0..n {
                a0_torsion[i * lanes + l] =
                    s_ddot0 * ip.bit_torque_n_m as f64 * tables.torsion_green[i].f64();
                a0_axial[i * lanes + l] =
                    s_ddot0 * ip.bit_weight_n as f64 * tables.axial_green[i].f64();
            }
        }
        let rock = initial_profile(tables, params);
        InitialState {
            rock_surface: rock.surface,
            rock_turns: rock.turns,
            rock_bit_turn: rock.bit_turn,
            rock_bit_angle: rock.bit_angle,
            rock_bit_level: rock.bit_level,
            rock_pending: rock.pending,
            torsion_history: consistent_history(&a0_torsion, tables.integrator, p.dt_s),
            axial_history: consistent_history(&a0_axial, tables.integrator, p.dt_s),
            static_lateral: lane_major(&offset_z, 2 * n),
            static_reaction: lane_major(&reaction_z, cells),
            static_offset_x: lane_major(&offset_x, cells),
            static_reaction_x: lane_major(&reaction_x, cells),
            static_shape: lane_major(&shape, 4 * n),
            xi_prev,
            xi_next,
            acc,
            bit_damping: params
                .iter()
                .map(|ip| R::of(ip.bit_damping_n_s_per_m as f64))
                .collect(),
            axial_last_inv: params
                .iter()
                .map(|ip| {
                    R::of(
                        1.0 / (a.last_pivot
                            + a.damper_coefficient * ip.bit_damping_n_s_per_m as f64),
                    )
                })
                .collect(),
        }
    }
}
