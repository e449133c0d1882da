//! Everything the step reads that is the same for every instance of one rod: operators and
//! their factors in the step's precision, gravity, pick layout, measure points and the drive
//! schedule. Built once per rod and shared by every batch (and, on the GPU, uploaded once).

use crate::integrate::effective::SystemTables;
use crate::integrate::scheme::Integrator;
use crate::model::bit::PickLayout;
use crate::model::params::{BitLaw, Params};
use crate::model::rock_surface::ProfileConstants;
use crate::model::rod::{LinearSystem, RodMatrices};
use crate::real::Real;

/// A measure point: linear interpolation between rod nodes `node` and `node + 1`.
#[derive(Clone, Copy, Debug)]
pub struct MeasurePoint {
    pub node: usize,
    pub weight: f64,
    /// The nearest node, whose contact the point reports.
    pub nearest: usize,
}

/// The drive's spin-up factor s(t) ∈ [0, 1] and its derivatives, and the nominal bit angle.
#[derive(Clone, Copy, Debug)]
pub struct DriveState {
    pub s: f64,
    pub s_dot: f64,
    pub s_ddot: f64,
    /// Ω·∫s dt modulo 2π, from the integer step count in f64.
    pub phase: f64,
}

#[derive(Clone, Debug)]
pub struct Tables<R> {
    pub params: Params,
    pub rod: RodMatrices,
    pub cells: usize,
    pub nodes: usize,
    pub integrator: Integrator,
    pub dt: R,
    pub damping: R,
    pub torsion: SystemTables<R>,
    pub axial: SystemTables<R>,
    pub lateral: SystemTables<R>,
    /// K⁻¹·e_bit of torsion and axial: the quasi-static shape the nominal bit load ramps along.
    pub torsion_green: Vec<R>,
    pub axial_green: Vec<R>,
    /// Whether the axial compression's geometric stiffness acts on the lateral beam.
    pub geometric: bool,
    /// Each lateral element's axial spring k_e (element 0 joins the drive to node 0, element e
    /// node e − 1 to node e): its compression is s·W₀ + k_e·(q̂_{e−1} − q̂_e).
    pub axial_spring: Vec<R>,
    /// Each element's geometric matrix per newton of compression, by its four distinct entries
    /// (6/(5l), 1/10, 2l/15, −l/30): see `geometric_coefficients`.
    pub geometric_unit: Vec<R>,
    pub omega: R,
    pub feed: R,
    pub rod_radius: R,
    pub stabilizer_radius: R,
    /// Rod nodes 0..this stand outside the hole (`hole::nodes_outside`): no wall meets them.
    pub outside_nodes: usize,
    pub friction_regularisation: R,
    /// Whether the friction's own-speed slope is implicit (`Params::implicit_friction`).
    pub implicit_friction: bool,
    pub pick_radius: Vec<R>,
    pub pick_cos0: Vec<R>,
    pub pick_sin0: Vec<R>,
    pub inv_radius_sum: R,
    pub radial_ratio: R,
    /// The bit–coal law, and for `depth_of_cut` its rock profile's constants and each pick's
    /// angle α_j0 in the profile's bins.
    pub bit_law: BitLaw,
    pub profile_bins: usize,
    pub profile: ProfileConstants<R>,
    pub pick_bins: Vec<R>,
    /// 1/δ (per m): a cutter's depth over the nominal revolution's.
    pub inv_advance: R,
    /// V/Ω (m per rad): the helix the nominal motion cuts.
    pub feed_per_rad: R,
    pub measure: Vec<MeasurePoint>,
    pub steps: u32,
    pub settle_steps: u32,
}

impl<R: Real> Tables<R> {
    /// Builds the tables of the rod described by `p` (its rod-level values; instance values such
    /// as hardness or clearance live in `InstanceParams`).
    pub fn new(p: &Params) -> Self {
        let rod = RodMatrices::new(p);
        let dt = p.dt_s;
        let c = p.damping_s;
        let cells = p.cells as usize;
        let picks = PickLayout::new(p);
        let cast = |v: &[f64]| v.iter().map(|&x| R::of(x)).collect::<Vec<R>>();
        let dl = p.cell_length_m();
        let measure = p
            .measure_points_m
            .iter()
            .map(|&y| {
                let u = (y / dl - 0.5).clamp(0.0, (cells - 1) as f64);
                let node = (u.floor() as usize).min(cells - 2);
                let weight = u - node as f64;
                let nearest = if weight < 0.5 { node } else { node + 1 };
                MeasurePoint {
                    node,
                    weight,
                    nearest,
                }
            })
            .collect();
        let advance = std::f64::consts::TAU * p.feed_m_s() / p.omega_rad_s();
        let system =
            |sys: &LinearSystem| SystemTables::new(&sys.mass, &sys.stiffness, p.integrator, dt, c);
        Tables {
            cells,
            nodes: rod.nodes,
            integrator: p.integrator,
            dt: R::of(dt),
            damping: R::of(c),
            torsion: system(&rod.torsion),
            axial: system(&rod.axial),
            lateral: system(&rod.lateral),
            geometric: p.geometric_stiffness,
            axial_spring: cast(&axial_springs(&rod)),
            geometric_unit: cast(&geometric_coefficients(&rod)),
            torsion_green: cast(&rod.torsion.green(cells)),
            axial_green: cast(&rod.axial.green(cells)),
            omega: R::of(p.omega_rad_s()),
            feed: R::of(p.feed_m_s()),
            rod_radius: R::of(p.rod_radius_m()),
            stabilizer_radius: R::of(p.rod_radius_m() + 0.5 * p.stabilizer_oversize_m),
            outside_nodes: crate::model::hole::nodes_outside(p, &rod.node_y),
            friction_regularisation: R::of(p.friction_regularisation_m_s),
            implicit_friction: p.implicit_friction,
            pick_radius: cast(&picks.radius_m),
            pick_cos0: picks.angle_rad.iter().map(|a| R::of(a.cos())).collect(),
            pick_sin0: picks.angle_rad.iter().map(|a| R::of(a.sin())).collect(),
            inv_radius_sum: R::of(1.0 / picks.radius_sum_m()),
            radial_ratio: R::of(p.pick_radial_force_ratio),
            bit_law: p.bit_law,
            profile_bins: p.rock_profile_bins as usize,
            profile: ProfileConstants::new(p.rock_profile_bins, advance),
            pick_bins: picks
                .angle_rad
                .iter()
                .map(|a| R::of(a * p.rock_profile_bins as f64 / std::f64::consts::TAU))
                .collect(),
            inv_advance: R::of(1.0 / advance),
            feed_per_rad: R::of(p.feed_m_s() / p.omega_rad_s()),
            measure,
            steps: p.steps(),
            settle_steps: p.settle_steps(),
            params: p.clone(),
            rod,
        }
    }

    /// The drive at step `step` (t = step·Δt): a half-cosine spin-up of speed and feed.
    pub fn drive(&self, step: u32) -> DriveState {
        drive_state(&self.params, step)
    }
}

/// The axial chain's spring behind each node (the lateral elements' order): the drive's (in
/// series with the first cell) from K's first diagonal less its neighbour's, the others from
/// the off-diagonal.
fn axial_springs(rod: &RodMatrices) -> Vec<f64> {
    let k = &rod.axial.stiffness;
    let n = rod.nodes;
    let mut out = vec![k.get(0, 0) + k.get(0, 1)];
    out.extend((1..n).map(|e| -k.get(e - 1, e)));
    out
}

/// `rod::geometric_element(1, l)` of each lateral element by its distinct entries [36, 3l, 4l²,
/// −l²]/(30l), from which the step forms N·G·w (tests/geometric_dynamics.rs checks the pass
/// against `RodMatrices::lateral_geometric_stiffness`, which assembles the full matrix).
fn geometric_coefficients(rod: &RodMatrices) -> Vec<f64> {
    (0..rod.nodes)
        .flat_map(|e| {
            let g = crate::model::rod::geometric_element(1.0, rod.element_length(e));
            [g[0][0], g[0][1], g[1][1], g[1][3]]
        })
        .collect()
}

/// s(t) = ½(1 − cos(π t/t_r)) for t < t_r, then 1; phase = Ω·∫₀ᵗ s.
pub fn drive_state(p: &Params, step: u32) -> DriveState {
    use std::f64::consts::{PI, TAU};
    let t = step as f64 * p.dt_s;
    let tr = p.spin_up_s;
    let omega = p.omega_rad_s();
    let (s, s_dot, s_ddot, integral) = if tr > 0.0 && t < tr {
        let x = PI * t / tr;
        (
            0.5 * (1.0 - x.cos()),
            0.5 * PI / tr * x.sin(),
            0.5 * (PI / tr).powi(2) * x.cos(),
            0.5 * t - 0.5 * tr / PI * x.sin(),
        )
    } else {
        (1.0, 0.0, 0.0, t - 0.5 * tr)
    };
    DriveState {
        s,
        s_dot,
        s_ddot,
        phase: (omega * integral).rem_euclid(TAU),
    }
}
