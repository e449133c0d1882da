//! What the step kernel reads, in one place: the uniform `StepConfig` (twin of `StepConfig` in
//! shaders/types.wgsl), the flat table buffer and the rows of the lane-major state buffer.

use bytemuck::{Pod, Zeroable};

use crate::integrate::effective::SystemTables;
use crate::integrate::scheme::Integrator;
use crate::model::instance::InstanceParams;
use crate::model::params::BitLaw;
use crate::observe;
use crate::setup::tables::MeasurePoint;
use crate::setup::Tables;

/// Systems in `StepConfig::systems`, in this order (the WGSL's SYS_* constants).
pub const SYS_TORSION: u32 = 0;
pub const SYS_AXIAL: u32 = 1;
pub const SYS_LATERAL_X: u32 = 2;
pub const SYS_LATERAL_Z: u32 = 3;

/// A row offset that names no row (a system whose velocity nothing reads).
pub const NO_ROW: u32 = u32::MAX;

/// WGSL's integrator codes.
pub fn integrator_code(i: Integrator) -> u32 {
    match i {
        Integrator::Houbolt => 0,
        Integrator::Newmark => 1,
    }
}

/// Where one linear system's tables and state live.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SystemConfig {
    pub n: u32,
    pub bandwidth: u32,
    /// Offsets into the table buffer.
    pub mass: u32,
    pub stiffness: u32,
    pub factor_l: u32,
    pub factor_inv_d: u32,
    /// First rows of the state buffer: 3 history slots of n rows, the force and the velocity
    /// (`NO_ROW` where nothing reads it: the lateral planes').
    pub history: u32,
    pub force: u32,
    pub velocity: u32,
    /// The force rows are every `force_stride`-th DOF's (system.rs `ForceRows`).
    pub force_stride: u32,
    /// The effective matrix's diagonal and first subdiagonal (`SystemTables::effective_*`), for
    /// the chains' per-lane pivots.
    pub effective_diagonal: u32,
    pub effective_lower: u32,
}

/// The kernel's uniform: sizes, the dispatch's step range, offsets and the rod's scalars.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct StepConfig {
    pub systems: [SystemConfig; 4],
    /// Lane stride of the state buffer, and how many lanes hold an instance.
    pub lanes: u32,
    pub active_lanes: u32,
    pub settle_steps: u32,
    pub cells: u32,
    pub nodes: u32,
    pub picks: u32,
    pub points: u32,
    pub integrator: u32,
    /// Lane 0 records a sample every this many steps (0: none).
    pub series_every: u32,
    // Table offsets.
    pub torsion_green: u32,
    pub axial_green: u32,
    pub pick_radius: u32,
    pub pick_cos0: u32,
    pub pick_sin0: u32,
    pub measure: u32,
    // State rows.
    pub xi_prev: u32,
    pub xi_next: u32,
    pub static_lateral: u32,
    pub static_reaction: u32,
    /// Each rod node's static x offset from the hole's centre, and the wall's static x reaction.
    pub static_offset_x: u32,
    pub static_reaction_x: u32,
    pub bit_damping: u32,
    pub axial_last_inv: u32,
    /// The predicted axial speed at the bit, for `bit_forces`.
    pub bit_speed_pred: u32,
    pub normal: u32,
    pub bouncing: u32,
    pub acc: u32,
    /// The static deflection from the design line (x plane's 2n rows, then z's).
    pub static_shape: u32,
    /// Table offsets of each element's axial spring and geometric entries (Tables).
    pub axial_spring: u32,
    pub geometric_unit: u32,
    /// 1: the axial compression's geometric stiffness acts on the beam.
    pub geometric: u32,
    // The rod's scalars.
    pub dt: f32,
    pub damping: f32,
    pub omega: f32,
    pub feed: f32,
    pub rod_radius: f32,
    pub stabilizer_radius: f32,
    pub friction_regularisation: f32,
    pub inv_radius_sum: f32,
    pub radial_ratio: f32,
    /// Whether the friction's own-speed slopes are implicit (per-lane pivots in the chains), and
    /// the scheme's damper coefficient they are multiplied by.
    pub implicit_friction: u32,
    pub damper_coefficient: f32,
    /// The self-compliances per node (tables) for the friction's correction: the lateral
    /// planes' A⁻¹(w, w), the torsion's and the axial chain's A⁻¹(i, i).
    pub lateral_compliance: u32,
    pub torsion_compliance: u32,
    pub axial_compliance: u32,
    /// Pads `observed_mask` to the 16-byte offset WGSL gives a vec4.
    pub observed_pad: [u32; 3],
    /// Bit k: node k is a measure point's nearest node, where `observe` reads the normal force,
    /// so `node_forces` stores it there (and at a stiff node, for `friction_correction`) only.
    pub observed_mask: [u32; 4],
    /// The bit–coal law (`BitLaw::code`) and, for `depth_of_cut`, the rock profile: its bins,
    /// the state rows of its surfaces E_b and turns T_b (`profile_bins` rows each), the bit's
    /// turn, angle and level and each pick's pending crossing (3 + 3·picks rows), each pick's angle
    /// in bins (a table), 1/δ and V/Ω.
    pub bit_law: u32,
    pub profile_bins: u32,
    pub rock_surface: u32,
    pub rock_turns: u32,
    pub rock_bit: u32,
    pub pick_bins: u32,
    pub inv_advance: f32,
    pub feed_per_rad: f32,
    /// `rock_surface::ProfileConstants`: δ, λ = δ/B, B/2π and 1/B.
    pub advance_per_turn: f32,
    pub feed_per_bin: f32,
    pub bins_per_rad: f32,
    pub inv_bins: f32,
    /// Rod nodes 0..this stand outside the hole: `contact_surface` gives them no wall
    /// (`Tables::outside_nodes`).
    pub outside_nodes: u32,
    /// Pads the struct to the 16-byte multiple WGSL rounds it to.
    pub outside_pad: [u32; 3],
}

/// The nodes whose normal force `observe` reads, as `StepConfig::observed_mask`'s bits: the
/// measure points' nearest nodes. `Tables::new` keeps them below `cells` (the bit's node has no
/// contact) and `MAX_CELLS` is 128, so every bit fits; a node outside the cells is left out
/// rather than indexing past the mask.
pub fn observed_mask(measure: &[MeasurePoint], cells: usize) -> [u32; 4] {
    let mut mask = [0u32; 4];
    for m in measure.iter().filter(|m| m.nearest < cells) {
        mask[m.nearest / 32] |= 1 << (m.nearest % 32);
    }
    mask
}

/// What changes between dispatches (a storage buffer: see `DispatchRange` in types.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct DispatchRange {
    /// This dispatch advances steps step_begin+1 ..= step_begin+step_count.
    pub step_begin: u32,
    pub step_count: u32,
    /// Samples of the time series recorded before this dispatch.
    pub series_base: u32,
    /// 1.0, read from this storage buffer so that the compiler cannot know it: the Kahan sums'
    /// `(t − sum) − y` is otherwise folded to zero by shader compilers that reassociate floats
    /// (lavapipe's NIR does).
    pub one: f32,
}

/// (field, byte offset) of a `#[repr(C)]` struct, for the layout test against naga.
macro_rules! field_offsets {
    ($t:ty; $($f:ident),* $(,)?) => {
        vec![$((
            stringify!($f),
            std::mem::offset_of!($t, $f),
            field_type(|s: &$t| &s.$f),
        )),*]
    };
}

/// The Rust type of a field ("f32", "[u32; 4]"), from an accessor of it.
fn field_type<S, T>(_: fn(&S) -> &T) -> &'static str {
    std::any::type_name::<T>()
}

/// A Pod struct as the layout test sees it: WGSL name, size, and per field in order its name,
/// offset and Rust type.
pub type StructLayout = (
    &'static str,
    usize,
    Vec<(&'static str, usize, &'static str)>,
);

/// Every Pod struct the device reads, with its WGSL name, size and field offsets.
pub fn device_structs() -> Vec<StructLayout> {
    vec![
        (
            "InstanceParams",
            std::mem::size_of::<InstanceParams>(),
            field_offsets!(InstanceParams; bit_weight_n, bit_torque_n_m, bit_damping_n_s_per_m,
                bit_contact_weight_n, bit_contact_torque_n_m, wall_clearance_m, wall_stiffness_n_per_m, wall_damping_n_s_per_m, wall_yield_m,
                wall_friction, axial_friction, stabilizer_clearance_m,
                stabilizer_stiffness_n_per_m, stabilizer_damping_n_s_per_m, stabilizer_friction,
                perturbation_std, perturbation_decay, perturbation_knot_steps, seed_lo, seed_hi,
                instance, stabilizer_mask),
        ),
        (
            "SystemConfig",
            std::mem::size_of::<SystemConfig>(),
            field_offsets!(SystemConfig; n, bandwidth, mass, stiffness, factor_l, factor_inv_d,
                history, force, velocity, force_stride, effective_diagonal, effective_lower),
        ),
        (
            "StepConfig",
            std::mem::size_of::<StepConfig>(),
            field_offsets!(StepConfig; systems, lanes, active_lanes,
                settle_steps, cells, nodes, picks, points, integrator, series_every,
                torsion_green, axial_green, pick_radius, pick_cos0, pick_sin0, measure, xi_prev,
                xi_next, static_lateral, static_reaction, static_offset_x, static_reaction_x, bit_damping, axial_last_inv,
                bit_speed_pred, normal, bouncing, acc, static_shape, axial_spring, geometric_unit,
                geometric, dt,
                damping, omega, feed, rod_radius, stabilizer_radius, friction_regularisation,
                inv_radius_sum, radial_ratio, implicit_friction, damper_coefficient, lateral_compliance,
                torsion_compliance, axial_compliance, observed_mask, bit_law, profile_bins,
                rock_surface, rock_turns, rock_bit, pick_bins, inv_advance, feed_per_rad,
                advance_per_turn, feed_per_bin, bins_per_rad, inv_bins, outside_nodes),
        ),
        (
            "DispatchRange",
            std::mem::size_of::<DispatchRange>(),
            field_offsets!(DispatchRange; step_begin, step_count, series_base, one),
        ),
    ]
}

/// A rod's device layout: the table buffer's contents, the uniform (without the dispatch's
/// fields) and the number of state rows per lane.
pub struct DeviceLayout {
    pub tables: Vec<f32>,
    pub config: StepConfig,
    pub rows: u32,
}

/// Appends rows to the state layout.
struct Rows(u32);
impl Rows {
    fn take(&mut self, n: usize) -> u32 {
        let at = self.0;
        self.0 += n as u32;
        at
    }
}

/// Appends a slice to the table buffer.
fn push(tables: &mut Vec<f32>, v: &[f32]) -> u32 {
    let at = tables.len() as u32;
    tables.extend_from_slice(v);
    at
}

/// A system's rows in the state buffer besides its history: which velocity rows it keeps and
/// how its force rows map to DOFs.
struct SystemRows {
    with_velocity: bool,
    force_stride: usize,
}

/// The chains' rows: a force and a velocity per DOF.
const CHAIN_ROWS: SystemRows = SystemRows {
    with_velocity: true,
    force_stride: 1,
};
/// The beam planes': a force per DOF (the geometric stiffness loads the rotations), no
/// velocity (nothing reads it).
const BEAM_ROWS: SystemRows = SystemRows {
    with_velocity: false,
    force_stride: 1,
};

fn push_system(
    tables: &mut Vec<f32>,
    rows: &mut Rows,
    sys: &SystemTables<f32>,
    shared: Option<SystemConfig>,
    layout: SystemRows,
) -> SystemConfig {
    let n = sys.mass.len();
    let (mass, stiffness, factor_l, factor_inv_d, effective_diagonal, effective_lower) =
        match shared {
            Some(s) => (
                s.mass,
                s.stiffness,
                s.factor_l,
                s.factor_inv_d,
                s.effective_diagonal,
                s.effective_lower,
            ),
            None => (
                push(tables, &sys.mass),
                push(tables, &sys.stiffness.lower),
                push(tables, &sys.factor.l),
                push(tables, &sys.factor.inv_d),
                push(tables, &sys.effective_diagonal),
                push(tables, &sys.effective_lower),
            ),
        };
    SystemConfig {
        n: n as u32,
        bandwidth: sys.factor.bandwidth as u32,
        mass,
        stiffness,
        factor_l,
        factor_inv_d,
        effective_diagonal,
        effective_lower,
        history: rows.take(3 * n),
        force: rows.take(n / layout.force_stride),
        force_stride: layout.force_stride as u32,
        velocity: if layout.with_velocity {
            rows.take(n)
        } else {
            NO_ROW
        },
    }
}

impl DeviceLayout {
    pub fn new(t: &Tables<f32>) -> Self {
        let mut tables = Vec::new();
        let mut rows = Rows(0);
        let torsion = push_system(&mut tables, &mut rows, &t.torsion, None, CHAIN_ROWS);
        let axial = push_system(&mut tables, &mut rows, &t.axial, None, CHAIN_ROWS);
        let lateral_x = push_system(&mut tables, &mut rows, &t.lateral, None, BEAM_ROWS);
        // The two planes share the beam's tables.
        let lateral_z = push_system(
            &mut tables,
            &mut rows,
            &t.lateral,
            Some(lateral_x),
            BEAM_ROWS,
        );
        let n = t.nodes;
        let picks = t.pick_radius.len();
        let points = t.measure.len();
        // Only the depth-of-cut law keeps a rock profile in the state.
        let cuts = t.bit_law == BitLaw::DepthOfCut;
        let profile_rows = if cuts { t.profile_bins } else { 0 };
        let measure: Vec<f32> = t
            .measure
            .iter()
            .flat_map(|m| [m.node as f32, m.weight as f32, m.nearest as f32])
            .collect();
        let config = StepConfig {
            systems: [torsion, axial, lateral_x, lateral_z],
            settle_steps: t.settle_steps,
            cells: t.cells as u32,
            nodes: n as u32,
            picks: picks as u32,
            points: points as u32,
            integrator: integrator_code(t.integrator),
            torsion_green: push(&mut tables, &t.torsion_green),
            axial_green: push(&mut tables, &t.axial_green),
            pick_radius: push(&mut tables, &t.pick_radius),
            pick_cos0: push(&mut tables, &t.pick_cos0),
            pick_sin0: push(&mut tables, &t.pick_sin0),
            measure: push(&mut tables, &measure),
            xi_prev: rows.take(picks),
            xi_next: rows.take(picks),
            static_lateral: rows.take(2 * n),
            static_reaction: rows.take(n - 1),
            static_offset_x: rows.take(n - 1),
            static_reaction_x: rows.take(n - 1),
            bit_damping: rows.take(1),
            axial_last_inv: rows.take(1),
            bit_speed_pred: rows.take(1),
            normal: rows.take(n),
            bouncing: rows.take(1),
            acc: rows.take(observe::slots(points)),
            static_shape: rows.take(4 * n),
            axial_spring: push(&mut tables, &t.axial_spring),
            geometric_unit: push(&mut tables, &t.geometric_unit),
            geometric: t.geometric as u32,
            dt: t.dt,
            damping: t.damping,
            omega: t.omega,
            feed: t.feed,
            rod_radius: t.rod_radius,
            stabilizer_radius: t.stabilizer_radius,
            friction_regularisation: t.friction_regularisation,
            inv_radius_sum: t.inv_radius_sum,
            radial_ratio: t.radial_ratio,
            implicit_friction: t.implicit_friction as u32,
            damper_coefficient: t.torsion.damper_coefficient as f32,
            lateral_compliance: push(
                &mut tables,
                &t.lateral
                    .self_compliance
                    .iter()
                    .step_by(2)
                    .copied()
                    .collect::<Vec<_>>(),
            ),
            torsion_compliance: push(&mut tables, &t.torsion.self_compliance),
            axial_compliance: push(&mut tables, &t.axial.self_compliance),
            observed_mask: observed_mask(&t.measure, t.cells),
            bit_law: t.bit_law.code(),
            profile_bins: t.profile_bins as u32,
            rock_surface: rows.take(profile_rows),
            rock_turns: rows.take(profile_rows),
            // The bit's turn, angle and level, then each pick's pending crossing [bin, E, T].
            rock_bit: rows.take(if cuts { 3 + 3 * picks } else { 0 }),
            pick_bins: push(&mut tables, &t.pick_bins),
            inv_advance: t.inv_advance,
            feed_per_rad: t.feed_per_rad,
            advance_per_turn: t.profile.advance_per_turn,
            feed_per_bin: t.profile.feed_per_bin,
            bins_per_rad: t.profile.bins_per_rad,
            inv_bins: t.profile.inv_bins,
            outside_nodes: t.outside_nodes as u32,
            ..Default::default()
        };
        DeviceLayout {
            tables,
            config,
            rows: rows.0,
        }
    }
}

/// Loop-header evaluations one invocation makes per step (each loop run counts its iterations
/// plus the final failed test), mirroring the loops of shaders/step.wgsl. llvmpipe (lavapipe)
/// stops every loop of an invocation once their total reaches 65 535 (gallivm's loop limiter),
/// which silently truncates long dispatches; the host keeps each dispatch under it.
pub fn loop_headers_per_step(c: &StepConfig) -> u64 {
    let run = |iterations: u64| iterations + 1;
    let system = |s: &SystemConfig| {
        let (n, bw) = (s.n as u64, s.bandwidth as u64);
        let prime = run(bw.min(n - 1) + 1);
        // Per row: the K·x band, the forward substitution's min(bw, i) entries.
        let forward = run(n) + (0..n).map(|i| run(bw) + run(bw.min(i))).sum::<u64>();
        let backward = run(n) + n * run(bw);
        prime + forward + backward
    };
    let (nodes, cells, picks, points) = (
        c.nodes as u64,
        c.cells as u64,
        c.picks as u64,
        c.points as u64,
    );
    let step = run(1)
        + run(picks)
        + run(nodes)
        + run(picks)
        + c.systems
            .iter()
            .enumerate()
            .map(|(k, s)| {
                // The chains' per-lane pivots: no substitution loops, only the K·x band's.
                if c.implicit_friction != 0 && k < 2 {
                    let (n, bw) = (s.n as u64, s.bandwidth as u64);
                    run(bw.min(n - 1) + 1) + run(n) + n * run(bw) + run(n)
                } else {
                    system(s)
                }
            })
            .sum::<u64>()
        + run(points)
        + run(cells)
        + if c.implicit_friction != 0 {
            // friction_correction, where a node's slope is stiff: the rows' clearing (lateral,
            // chains), the nodes (each stiff one with its speed's Newton steps), two solve_shared
            // and the update.
            let lateral = &c.systems[SYS_LATERAL_X as usize];
            let (n, bw) = (lateral.n as u64, lateral.bandwidth as u64);
            let solve = run(n - 1)
                + (1..n).map(|i| run(bw.min(i))).sum::<u64>()
                + run(n)
                + run(n - 1)
                + (1..n).map(|ii| run(bw.min(ii))).sum::<u64>();
            let newton =
                run(crate::backend::cpu::batch::friction_correction::SPEED_ITERATIONS as u64);
            // Then each chain: its force rows copied, solve_chain's two sweeps and the update.
            let chain = 4 * run(nodes);
            run(n) + run(nodes) + run(cells) + cells * newton + 2 * solve + run(n) + 2 * chain
        } else {
            0
        }
        + if c.geometric != 0 {
            run(nodes) + nodes * run(2) + run(2)
        } else {
            0
        };
    step
}

/// llvmpipe's per-invocation loop budget, with a margin.
pub const SOFTWARE_LOOP_BUDGET: u64 = 60_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_observed_mask_marks_each_measure_points_node_and_never_the_bits() {
        let at = |nearest: usize| MeasurePoint {
            node: nearest.min(127),
            weight: 0.0,
            nearest,
        };
        // 128 cells, the most a rod may have: nodes 0..=127 meet the wall, node 128 is the bit's.
        let mask = observed_mask(&[at(0), at(31), at(32), at(127), at(128), at(31)], 128);
        assert_eq!(mask, [1 | 1 << 31, 1, 0, 1 << 31]);
    }
}
