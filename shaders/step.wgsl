// The step kernel: one invocation integrates one instance for `range.step_count` steps. The host
// prepends types.wgsl, rng.wgsl and the constants generated from the Rust side (slots, systems,
// integrator codes, streams, workgroup size).
//
// Its Rust twin, the reference step, runs the same functions over lane-major batches; each WGSL
// function below has the Rust function of the same name (or the one given):
//
//   WGSL                                  Rust
//   run_steps, step_to                    backend/cpu/batch/mod.rs       Batch::run_with, Batch::step
//   check_divergence, state_diverged      backend/cpu/batch/mod.rs       Batch::check_divergence; observe.rs
//   knot_normal, ou_step,                 setup/perturbation.rs;         knot_normal, ou_step;
//     advance_perturbations               backend/cpu/batch/mod.rs       Batch::advance_perturbations
//   node_forces                           backend/cpu/batch/forces.rs    Batch::base_forces, base_row, then
//                                                                        Batch::contact_forces, contact_row
//   contact_surface                       backend/cpu/batch/contact.rs   contact_surface (per batch, in ContactRows)
//   geometric_forces                      backend/cpu/batch/geometric.rs Batch::geometric_forces,
//                                                                        geometric_block
//   bit_forces                            backend/cpu/batch/forces.rs    Batch::bit_forces
//   predict, integrate_system, entry      integrate/system.rs            predict, integrate_system, enter
//   observe, lateral_offset,              backend/cpu/batch/observation.rs  Batch::observe, lateral_offset,
//     axial_vibration, bit_speed_ratio                                   axial_vibration, bit_speed_ratio
//   record_sample                         backend/cpu/batch/observation.rs  Batch::sample
//
// The twins compute the same operations in the same order per instance, so the two backends
// agree to f32 rounding (tests/gpu_agreement.rs); where the CPU hoists work out of the step for
// vectorisation (the contact surface per node and lane, the rod-wide sums over lanes), it says so.
//
// Memory: `state` holds every per-instance vector lane-major, row r of lane l at r·lanes + l, as
// on the CPU, so neighbouring invocations touch neighbouring words; the sweeps' pivoted row lives
// in private memory. backend/traffic.rs counts the words each function loads and stores.

@group(0) @binding(0) var<uniform> cfg: StepConfig;
@group(0) @binding(1) var<storage, read> tables: array<f32>;
// Per step: (s, ṡ, s̈, phase) of the drive, computed on the host in f64 as DriveState.
@group(0) @binding(2) var<storage, read> drive: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> instances: array<InstanceParams>;
@group(0) @binding(4) var<storage, read_write> state: array<f32>;
// Lane 0's time series for `auger simulate --backend gpu`: per sample, (x, z, radius, axial
// velocity) per measure point, then the bit speed ratio.
@group(0) @binding(5) var<storage, read_write> series: array<f32>;
@group(0) @binding(6) var<storage, read> range: DispatchRange;

var<private> lane: u32;
var<private> ip: InstanceParams;
// The largest penetration of this step's contact pass (NaN-carrying), as the CPU's
// `worst_penetration`.
var<private> worst_penetration: f32;
// This step's sums over the cells of the axial friction against the feed and of the normal
// forces, as the CPU's observation sums them (node_forces).
var<private> rod_friction: f32;
var<private> rod_normal: f32;
// Which way Houbolt's two increment slots are rotated this step (0 under Newmark): the CPU swaps
// its slots' vectors after each step, the kernel swaps their roles (integrate_system).
var<private> parity: u32;
// The forward sweep's pivoted row, which the backward sweep finishes (integrate_system): in the
// invocation's private memory, not the state buffer, sized for the longest system any rod may
// have (MAX_DOFS, from the Rust side). Private, not function-scope, so that it is zeroed once per
// invocation and not at every call.
var<private> pivoted: array<f32, MAX_DOFS>;
// The implicit friction's slopes e per node (torsion at i, axial at nodes + i; forces.rs
// `friction_damping`), from node_forces to the chains' sweeps, and those sweeps' inverse pivots
// (system.rs `LaneDampers`): private like `pivoted`, so they cost the state buffer nothing.
var<private> friction_damping: array<f32, MAX_DOFS>;
var<private> inv_pivot: array<f32, MAX_DOFS>;
// The friction's linearisation per node (friction_correction.rs `SlopeRow`: nx, nz, the
// torsion's own slope β·c where the node takes the correction, else 0, and the predicted slip
// speed; then the predicted slips' increment parts, lateral, torsion, axial, and the predicted
// axial speed), from node_forces to friction_correction, whether any node took it this step,
// and this step's increments per node (lateral x and z at w, torsion, axial).
var<private> friction_slope: array<vec4<f32>, MAX_NODES>;
var<private> friction_predicted: array<vec4<f32>, MAX_NODES>;
var<private> any_stiff: bool;
var<private> newest_increment: array<vec4<f32>, MAX_NODES>;
// friction_correction's chain changes per node (the torsion's moment, the axial force).
var<private> chain_force: array<vec2<f32>, MAX_NODES>;

// Index of row `row` of this invocation's lane.
fn at(row: u32) -> u32 {
    return row * cfg.lanes + lane;
}

// Index of history slot `slot` (logical: u[n], then the two increments as rotated) of DOF `i`
// of system `sys`.
fn hist(sys: u32, slot: u32, i: u32) -> u32 {
    let c = cfg.systems[sys];
    var physical = slot;
    if slot > 0u {
        physical = 1u + (slot - 1u + parity) % 2u;
    }
    return at(c.history + physical * c.n + i);
}

// Predicted displacement and velocity of DOF i at t[n+1] (system.rs `predict`).
fn predict(sys: u32, i: u32) -> vec2<f32> {
    let a = state[hist(sys, 0u, i)];
    let b = state[hist(sys, 1u, i)];
    let c = state[hist(sys, 2u, i)];
    let dt = cfg.dt;
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        return vec2<f32>(a + 2.0 * b - c, (2.5 * b - 1.5 * c) / dt);
    }
    return vec2<f32>(a + dt * b + 0.5 * dt * dt * c, b + dt * c);
}

// The predictor's increment Δₚ = uₚ − u[n] of DOF i (system.rs `predicted_increment`).
fn predicted_increment(sys: u32, i: u32) -> f32 {
    let b = state[hist(sys, 1u, i)];
    let c = state[hist(sys, 2u, i)];
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        return 2.0 * b - c;
    }
    return cfg.dt * b + 0.5 * cfg.dt * cfg.dt * c;
}

fn is_stabilizer(node: u32) -> bool {
    return ((ip.stabilizer_mask[node / 32u] >> (node % 32u)) & 1u) == 1u;
}

// Whether a measure point reports node `node`'s contact (observe reads its normal force).
fn is_observed(node: u32) -> bool {
    return ((cfg.observed_mask[node / 32u] >> (node % 32u)) & 1u) == 1u;
}

@compute @workgroup_size(WORKGROUP_SIZE)
fn run_steps(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x >= cfg.active_lanes {
        return;
    }
    lane = gid.x;
    ip = instances[gid.x];
    for (var k = 0u; k < range.step_count; k++) {
        step_to(range.step_begin + k + 1u);
    }
}

// Batch::diverged_slot and lane_diverged.
fn diverged_slot() -> u32 {
    return at(cfg.acc + cfg.points * SLOT_PER_POINT + SLOT_DIVERGED_STEP);
}

fn lane_diverged() -> bool {
    return state[diverged_slot()] > 0.0;
}

// Batch::step: advances this lane from step next − 1 to step `next`; a diverged lane stops.
fn step_to(next: u32) {
    if lane_diverged() {
        return;
    }
    let d = drive[next];
    parity = select(0u, (next - 1u) % 2u, cfg.integrator == INTEGRATOR_HOUBOLT);
    advance_perturbations(next);
    node_forces(d);
    geometric_forces(d);
    bit_forces(d, next);
    let damped = cfg.implicit_friction != 0u;
    integrate_system(SYS_TORSION, false, damped, 0u);
    integrate_system(SYS_AXIAL, true, damped, cfg.nodes);
    integrate_system(SYS_LATERAL_X, false, false, 0u);
    integrate_system(SYS_LATERAL_Z, false, false, 0u);
    if damped && any_stiff {
        friction_correction();
    }
    if check_divergence(next) {
        return;
    }
    if next > cfg.settle_steps {
        observe(d, f32(next - cfg.settle_steps));
    }
    if cfg.series_every > 0u && next % cfg.series_every == 0u && lane == 0u {
        record_sample(d, next);
    }
}

// Non-finite test on the bits: compilers may assume floats are never NaN and fold `x != x`.
fn is_finite_f32(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

// observe::state_diverged.
fn state_diverged(probes: vec4<f32>, worst: f32, bound: f32) -> bool {
    let finite = is_finite_f32(probes.x) && is_finite_f32(probes.y) && is_finite_f32(probes.z)
        && is_finite_f32(probes.w);
    return !finite || !is_finite_f32(worst) || worst > bound;
}

// Batch::check_divergence: records the step and reports whether this lane left its bounds.
fn check_divergence(next: u32) -> bool {
    let bit = cfg.nodes - 1u;
    let probes = vec4<f32>(
        state[hist(SYS_TORSION, 0u, bit)],
        state[hist(SYS_AXIAL, 0u, bit)],
        state[hist(SYS_LATERAL_X, 0u, 2u * bit)],
        state[hist(SYS_LATERAL_Z, 0u, 2u * bit)]
    );
    let bound = DIVERGENCE_YIELD_MULTIPLE * ip.wall_yield_m;
    if state_diverged(probes, worst_penetration, bound) {
        state[diverged_slot()] = f32(next);
        return true;
    }
    return false;
}

fn knot_normal(j: u32, knot: u32) -> f32 {
    let w = rng_block(ip.seed_lo, ip.seed_hi, ip.instance, STREAM_PICK_BASE + j, knot);
    return normal_f32(w.x, w.y);
}

fn ou_step(prev: f32, normal: f32) -> f32 {
    let a = ip.perturbation_decay;
    return a * prev + sqrt(1.0 - a * a) * ip.perturbation_std * normal;
}

fn advance_perturbations(next: u32) {
    let k = ip.perturbation_knot_steps;
    if next % k == 0u {
        let knot = next / k;
        for (var j = 0u; j < cfg.picks; j++) {
            let prev = state[at(cfg.xi_next + j)];
            state[at(cfg.xi_prev + j)] = prev;
            state[at(cfg.xi_next + j)] = ou_step(prev, knot_normal(j, knot + 1u));
        }
    }
}

// What rod node `node` meets: nothing outside the hole, else the wall or its stabilizer
// (contact.rs `contact_surface`; the CPU lays it out per node and lane once per batch, the same
// choice).
struct Surface {
    clearance_m: f32,
    stiffness_n_per_m: f32,
    damping_n_s_per_m: f32,
    friction: f32,
    axial_friction: f32,
    radius_m: f32,
}

// Outside the hole the gap never closes: the largest f32 as clearance (contact.rs
// `NO_WALL_CLEARANCE_M`), and no stiffness, damping or friction.
const NO_WALL_CLEARANCE_M: f32 = 3.4028235e38;

fn contact_surface(node: u32) -> Surface {
    if node < cfg.outside_nodes {
        return Surface(NO_WALL_CLEARANCE_M, 0.0, 0.0, 0.0, 0.0, cfg.rod_radius);
    }
    if is_stabilizer(node) {
        return Surface(
            ip.stabilizer_clearance_m,
            ip.stabilizer_stiffness_n_per_m,
            ip.stabilizer_damping_n_s_per_m,
            ip.stabilizer_friction,
            ip.stabilizer_friction,
            cfg.stabilizer_radius
        );
    }
    return Surface(
        ip.wall_clearance_m,
        ip.wall_stiffness_n_per_m,
        ip.wall_damping_n_s_per_m,
        ip.wall_friction,
        ip.axial_friction,
        cfg.rod_radius
    );
}

// The base forces at every node and the gap element at each cell's node, in one loop over the
// nodes (forces.rs `base_forces` then `contact_forces`, which the CPU keeps as two passes so
// that each vectorises): the predicted speeds stay in registers, each force row is written once,
// and the rod-wide friction and normal sums and the worst penetration are kept for `observe`.
fn node_forces(d: vec4<f32>) {
    let s = d.x;
    let s_dot = d.y;
    let s_ddot = d.z;
    let n = cfg.nodes;
    let bit = n - 1u;
    let tor = cfg.systems[SYS_TORSION];
    let ax = cfg.systems[SYS_AXIAL];
    let f_x = cfg.systems[SYS_LATERAL_X].force;
    let f_z = cfg.systems[SYS_LATERAL_Z].force;
    let t0 = ip.bit_torque_n_m;
    let w0 = ip.bit_weight_n;
    let vreg2 = cfg.friction_regularisation * cfg.friction_regularisation;
    worst_penetration = -3.4028235e38;
    any_stiff = false;
    rod_friction = 0.0;
    rod_normal = 0.0;
    for (var i = 0u; i < n; i++) {
        // Gravity, the nominal motion's inertia and the quasi-static split's correction terms.
        let jt = tables[tor.mass + i];
        let ma = tables[ax.mass + i];
        let gt = tables[cfg.torsion_green + i];
        let ga = tables[cfg.axial_green + i];
        var ft = -jt * cfg.omega * s_dot + s_ddot * t0 * jt * gt;
        var fa = -ma * cfg.feed * s_dot + s_ddot * w0 * ma * ga;
        if i == bit {
            ft = ft + (s + s_dot * cfg.damping) * t0;
            fa = fa + (s + s_dot * cfg.damping) * w0;
        }
        let qt = predict(SYS_TORSION, i).y;
        let qa = predict(SYS_AXIAL, i).y;
        let omega_pred = s * cfg.omega - s_dot * t0 * gt + qt;
        let speed_pred = s * cfg.feed - s_dot * w0 * ga + qa;
        if i == bit {
            // The bit's node has no wall contact; only the bit's load acts on its lateral rows.
            state[at(cfg.bit_speed_pred)] = speed_pred;
            state[at(tor.force + i)] = ft;
            state[at(ax.force + i)] = fa;
            state[at(f_x + 2u * i)] = 0.0;
            state[at(f_z + 2u * i)] = 0.0;
            friction_damping[i] = 0.0;
            friction_damping[n + i] = 0.0;
            continue;
        }
        // The dynamic gap element (contact_row), branch-free: off the wall the normal force is
        // zero, which zeroes every force term; the direction of max(r, tiny) keeps a centred
        // rod at 0, not NaN.
        let w = 2u * i;
        let px = predict(SYS_LATERAL_X, w);
        let pz = predict(SYS_LATERAL_Z, w);
        // The offset from the hole's centre (a straight hole's x offset is 0).
        let x = state[at(cfg.static_offset_x + i)] + px.x;
        let vx = px.y;
        let vz = pz.y;
        let z = state[at(cfg.static_lateral + w)] + pz.x;
        let fx_static = state[at(cfg.static_reaction_x + i)];
        let fz_static = state[at(cfg.static_reaction + i)];
        let surface = contact_surface(i);
        let clr = surface.clearance_m;
        let kw = surface.stiffness_n_per_m;
        let cw = surface.damping_n_s_per_m;
        let mu = surface.friction;
        let mu_axial = surface.axial_friction;
        let radius = surface.radius_m;
        let rr = sqrt(x * x + z * z);
        let e = rr - clr;
        let nx = x / max(rr, TINY);
        let nz = z / max(rr, TINY);
        let e_dot = vx * nx + vz * nz;
        let pushed = max(kw * min(e, ip.wall_yield_m) + cw * e_dot, 0.0);
        let normal_force = select(0.0, pushed, e > 0.0);
        let slip = omega_pred * radius + (vx * nz - vz * nx);
        let va = speed_pred;
        let slip2 = slip * slip + va * va + vreg2;
        let inv_slip = 1.0 / sqrt(slip2);
        let ft_wall = -mu * normal_force * slip * inv_slip;
        let fa_wall = -mu_axial * normal_force * va * inv_slip;
        // Each chain's slope in its own speed times the damper coefficient (contact_block).
        let inv_slip3 = inv_slip * inv_slip * inv_slip;
        let slope_scale = cfg.damper_coefficient * normal_force * inv_slip3;
        friction_damping[i] = slope_scale * mu * radius * radius * (va * va + vreg2);
        friction_damping[n + i] = slope_scale * mu_axial * (slip * slip + vreg2);
        // The torsion's slope in the slip as a stiffness on its increment part, where the
        // node's largest slope is stiff against its summed compliance (contact_block).
        let beta_c = slope_scale * mu * (va * va + vreg2);
        let compliance = tables[cfg.lateral_compliance + i]
            + radius * radius * tables[cfg.torsion_compliance + i]
            + tables[cfg.axial_compliance + i];
        let ratio = slope_scale * max(mu, mu_axial) * slip2 * compliance;
        let stiff = cfg.implicit_friction != 0u && ratio > STIFF_SLOPE;
        if stiff {
            let lateral_pred = predicted_increment(SYS_LATERAL_X, w) * nz
                - predicted_increment(SYS_LATERAL_Z, w) * nx;
            let torsion_pred = radius * predicted_increment(SYS_TORSION, i);
            let axial_pred = predicted_increment(SYS_AXIAL, i);
            friction_slope[i] = vec4<f32>(nx, nz, beta_c, slip);
            friction_predicted[i] = vec4<f32>(lateral_pred, torsion_pred, axial_pred, va);
            any_stiff = true;
        } else {
            friction_slope[i].z = 0.0;
        }
        // Node i's w row; its ψ row is the geometric stiffness's alone.
        state[at(f_x + w)] = 0.0 - fx_static - normal_force * nx + ft_wall * nz;
        state[at(f_z + w)] = 0.0 - fz_static - normal_force * nz - ft_wall * nx;
        state[at(tor.force + i)] = ft + ft_wall * radius;
        state[at(ax.force + i)] = fa + fa_wall;
        // Read only at the measure points' nodes (observe) and the stiff ones
        // (friction_correction): the other nodes' rows would be stores nobody reads.
        if stiff || is_observed(i) {
            state[at(cfg.normal + i)] = normal_force;
        }
        rod_friction = rod_friction - fa_wall;
        rod_normal = rod_normal + normal_force;
        // The running maximum carries a NaN or ∞ once seen.
        if e > worst_penetration || !is_finite_f32(e) {
            worst_penetration = e;
        }
    }
}

// The axial compression's geometric stiffness (geometric.rs): element by element from the chuck,
// N_e = s·W₀ + k_e·(q̂_{e−1} − q̂_e) at the predicted state times the element's consistent
// geometric matrix on the deflection from the design line, added to the lateral rows. The node
// behind the element stays in registers (its deflection and its two rows per plane), so every
// row is read and written once, as on the CPU.
fn geometric_forces(d: vec4<f32>) {
    if cfg.geometric == 0u {
        return;
    }
    let n = cfg.nodes;
    let s = d.x;
    let w0 = ip.bit_weight_n;
    // Every row base the element loop reads, hoisted out of it (`hist`'s per-call lookups were
    // most of the pass on llvmpipe).
    let axial = history_rows(SYS_AXIAL);
    let lateral = array<vec3<u32>, 2>(history_rows(SYS_LATERAL_X), history_rows(SYS_LATERAL_Z));
    let force = array<u32, 2>(cfg.systems[SYS_LATERAL_X].force, cfg.systems[SYS_LATERAL_Z].force);
    var behind = 0.0;
    // Per plane (x, z): the node behind's deflection (w, ψ) and its rows still taking forces.
    var back_w = array<vec2<f32>, 2>(vec2<f32>(0.0), vec2<f32>(0.0));
    var back_f = array<vec2<f32>, 2>(vec2<f32>(0.0), vec2<f32>(0.0));
    for (var e = 0u; e < n; e++) {
        let ahead = predicted_at(axial, e);
        let compression = s * w0 + tables[cfg.axial_spring + e] * (behind - ahead);
        let u = cfg.geometric_unit + 4u * e;
        let unit = vec4<f32>(tables[u], tables[u + 1u], tables[u + 2u], tables[u + 3u]);
        for (var plane = 0u; plane < 2u; plane++) {
            let shape = cfg.static_shape + 2u * n * plane;
            let rows = lateral[plane];
            let front = vec2<f32>(
                state[at(shape + 2u * e)] + predicted_at(rows, 2u * e),
                state[at(shape + 2u * e + 1u)] + predicted_at(rows, 2u * e + 1u)
            );
            let w1 = back_w[plane].x;
            let p1 = back_w[plane].y;
            let dw = w1 - front.x;
            let g0 = unit.x * dw + unit.y * (p1 + front.y);
            let g1 = unit.y * dw + unit.z * p1 + unit.w * front.y;
            let g3 = unit.y * dw + unit.w * p1 + unit.z * front.y;
            let left = back_f[plane] + compression * vec2<f32>(g0, g1);
            if e > 0u {
                state[at(force[plane] + 2u * e - 2u)] = left.x;
                state[at(force[plane] + 2u * e - 1u)] = left.y;
            }
            back_w[plane] = front;
            back_f[plane] = vec2<f32>(state[at(force[plane] + 2u * e)] - compression * g0, compression * g3);
        }
        behind = ahead;
    }
    // The bit's node has no element ahead of it.
    let bit = 2u * (n - 1u);
    for (var plane = 0u; plane < 2u; plane++) {
        state[at(force[plane] + bit)] = back_f[plane].x;
        state[at(force[plane] + bit + 1u)] = back_f[plane].y;
    }
}

// The rows of system `sys`'s three history slots (logical order, as `hist`), for this step.
fn history_rows(sys: u32) -> vec3<u32> {
    let c = cfg.systems[sys];
    let first = 1u + parity % 2u;
    let second = 1u + (1u + parity) % 2u;
    return vec3<u32>(c.history, c.history + first * c.n, c.history + second * c.n);
}

// `predict(sys, i).x` from `history_rows(sys)`: the predicted displacement alone.
fn predicted_at(rows: vec3<u32>, i: u32) -> f32 {
    let a = state[at(rows.x + i)];
    let b = state[at(rows.y + i)];
    let c = state[at(rows.z + i)];
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        return a + 2.0 * b - c;
    }
    let dt = cfg.dt;
    return a + dt * b + 0.5 * dt * dt * c;
}

// The bit–coal law at the predicted state (bit.rs `bit_forces`).
fn bit_forces(d: vec4<f32>, next: u32) {
    if cfg.bit_law == BIT_LAW_RATE {
        rate_bit_forces(d, next);
    } else if cfg.bit_law == BIT_LAW_PRESCRIBED {
        prescribed_bit_forces(d, next);
    } else {
        depth_of_cut_bit_forces(d, next);
    }
}

// The bit's twist φ = q̂ − s·T₀·g (bit.rs `bit_angles`); its angle is Ω∫s − s·T₀·g + q̂.
fn bit_wound(d: vec4<f32>) -> f32 {
    return d.x * ip.bit_torque_n_m * tables[cfg.torsion_green + cfg.nodes - 1u];
}

fn pick_xi(j: u32, frac: f32) -> f32 {
    let xa = state[at(cfg.xi_prev + j)];
    let xb = state[at(cfg.xi_next + j)];
    return xa + frac * (xb - xa);
}

// Pick j's direction π + α_j (eq. 9), α_j = α_j0 + θ.
fn pick_direction(j: u32, sin_a: f32, cos_a: f32) -> vec2<f32> {
    let c0 = tables[cfg.pick_cos0 + j];
    let s0 = tables[cfg.pick_sin0 + j];
    return vec2<f32>(c0 * cos_a - s0 * sin_a, s0 * cos_a + c0 * sin_a);
}

fn add_bit_loads(weight: f32, torque: f32, fx: f32, fz: f32) {
    let bit = cfg.nodes - 1u;
    let k_a = at(cfg.systems[SYS_AXIAL].force + bit);
    state[k_a] = state[k_a] - weight;
    let k_t = at(cfg.systems[SYS_TORSION].force + bit);
    state[k_t] = state[k_t] - torque;
    let k_x = at(cfg.systems[SYS_LATERAL_X].force + 2u * bit);
    let k_z = at(cfg.systems[SYS_LATERAL_Z].force + 2u * bit);
    state[k_x] = state[k_x] + fx;
    state[k_z] = state[k_z] + fz;
}

fn knot_fraction(next: u32) -> f32 {
    let knot_steps = ip.perturbation_knot_steps;
    return f32(next % knot_steps) / f32(knot_steps);
}

struct PickSums {
    torque: f32,
    xi_sum: f32,
    fx: f32,
    fz: f32,
}

// The picks' sums under `rate` and `prescribed` (bit.rs `pick_sums`): pick j's tangential force
// (T₀/Σr)·(base + s·ξ_j), the torque, Σξ_j and the radial pushes along π + α_j.
fn pick_sums(d: vec4<f32>, next: u32, base: f32) -> PickSums {
    let s = d.x;
    let frac = knot_fraction(next);
    let q_bit = predict(SYS_TORSION, cfg.nodes - 1u).x;
    let angle = d.w - bit_wound(d) + q_bit;
    let sin_a = sin(angle);
    let cos_a = cos(angle);
    let tangential_unit = ip.bit_torque_n_m * cfg.inv_radius_sum;
    var sums = PickSums(0.0, 0.0, 0.0, 0.0);
    for (var j = 0u; j < cfg.picks; j++) {
        let xi = pick_xi(j, frac);
        let tangential = tangential_unit * (base + s * xi);
        sums.torque = sums.torque + tables[cfg.pick_radius + j] * tangential;
        sums.xi_sum = sums.xi_sum + xi;
        let dir = pick_direction(j, sin_a, cos_a);
        let radial = cfg.radial_ratio * tangential;
        sums.fx = sums.fx - radial * dir.x;
        sums.fz = sums.fz - radial * dir.y;
    }
    return sums;
}

// `rate` (bit.rs `rate_block`).
fn rate_bit_forces(d: vec4<f32>, next: u32) {
    let s = d.x;
    let s_dot = d.y;
    let bit = cfg.nodes - 1u;
    let k_a = at(cfg.systems[SYS_AXIAL].force + bit);
    let c_bit = state[at(cfg.bit_damping)];
    let v_bit = state[at(cfg.bit_speed_pred)];
    let cutting = v_bit > 0.0;
    state[at(cfg.bouncing)] = select(1.0, 0.0, cutting);
    let w0 = ip.bit_weight_n;
    if !cutting {
        let q_dot = predict(SYS_AXIAL, bit).y;
        state[k_a] = state[k_a] + c_bit * q_dot;
        return;
    }
    let sums = pick_sums(d, next, v_bit / cfg.feed);
    let inv_picks = 1.0 / f32(cfg.picks);
    let explicit_weight = c_bit * (s * cfg.feed - s_dot * w0 * tables[cfg.axial_green + bit])
        + s * w0 * sums.xi_sum * inv_picks;
    add_bit_loads(explicit_weight, sums.torque, sums.fx, sums.fz);
}

// `prescribed` (bit.rs `prescribed_block`): the nominal loads with the picks' perturbations,
// whatever the bit does; it never bounces.
fn prescribed_bit_forces(d: vec4<f32>, next: u32) {
    let s = d.x;
    state[at(cfg.bouncing)] = 0.0;
    let sums = pick_sums(d, next, s);
    let inv_picks = 1.0 / f32(cfg.picks);
    let w0 = ip.bit_weight_n;
    add_bit_loads(s * w0 + s * w0 * sums.xi_sum * inv_picks, sums.torque, sums.fx, sums.fz);
}

// `depth_of_cut` (bit.rs `depth_of_cut_block`): each pick cuts the depth between the bit and the
// surface the pick ahead left (rock_surface.wgsl), and records the surface it leaves.
fn depth_of_cut_bit_forces(d: vec4<f32>, next: u32) {
    let s = d.x;
    let bit = cfg.nodes - 1u;
    let frac = knot_fraction(next);
    let q_bit = predict(SYS_TORSION, bit).x;
    let wound = bit_wound(d);
    let angle = d.w - wound + q_bit;
    let twist = q_bit - wound;
    let w0 = ip.bit_weight_n;
    let t0 = ip.bit_torque_n_m;
    let wf = ip.bit_contact_weight_n;
    let tf = ip.bit_contact_torque_n_m;
    let q_axial = predict(SYS_AXIAL, bit).x;
    let offset = q_axial - s * w0 * tables[cfg.axial_green + bit];
    let w = offset - cfg.feed_per_rad * twist;
    let pos = advance_bit(angle, w);
    let sin_a = sin(angle);
    let cos_a = cos(angle);
    let inv_picks = 1.0 / f32(cfg.picks);
    let cut_unit = (w0 - wf) * cfg.inv_advance;
    let tangential_unit = (t0 - tf) * cfg.inv_radius_sum * f32(cfg.picks) * cfg.inv_advance;
    let contact_w = wf * inv_picks;
    let contact_t = tf * inv_picks;
    var weight = 0.0;
    var torque = 0.0;
    var fx = 0.0;
    var fz = 0.0;
    var bouncing = 1.0;
    for (var j = 0u; j < cfg.picks; j++) {
        let spot = cutter_spot(pos, tables[cfg.pick_bins + j]);
        let depth = depth_at(pos, spot);
        let cutting = depth > 0.0;
        if cutting {
            let load = 1.0 + pick_xi(j, frac);
            weight = weight + cut_unit * depth * load + contact_w;
            let tangential = tangential_unit * depth * load;
            torque = torque + tables[cfg.pick_radius + j] * tangential + contact_t;
            let dir = pick_direction(j, sin_a, cos_a);
            let radial = cfg.radial_ratio * tangential;
            fx = fx - radial * dir.x;
            fz = fz - radial * dir.y;
            bouncing = 0.0;
        }
        settle_crossing(pos, spot, j, cutting);
    }
    state[at(cfg.bouncing)] = bouncing;
    add_bit_loads(weight, torque, fx, fz);
}

// The scheme's constants, computed once per system step (system.rs `HouboltForm`,
// `NewmarkForm`), by the term of `entry` they enter: Houbolt (1/Δt², c/Δt), Newmark (4/Δt, c).
struct Form {
    rhs: f32,
    combo: f32,
}

fn scheme_form() -> Form {
    let dt = cfg.dt;
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        return Form(1.0 / (dt * dt), cfg.damping / dt);
    }
    return Form(4.0 / dt, cfg.damping);
}

// A DOF's right-hand side without K·x, and the vector K multiplies (system.rs `enter` and
// `Form::entry`).
// With `damped`, the DOF's implicit friction adds e·Δₚ to the right-hand side (system.rs
// `lane_pivot_block`'s `enter_damped`; Δₚ is `Form::predicted_increment`).
fn entry(sys: u32, c: SystemConfig, form: Form, j: u32, damped: bool, damping_base: u32) -> vec2<f32> {
    let u = state[hist(sys, 0u, j)];
    let h1 = state[hist(sys, 1u, j)];
    let h2 = state[hist(sys, 2u, j)];
    var f = 0.0;
    if j % c.force_stride == 0u {
        f = state[at(c.force + j / c.force_stride)];
    }
    let mass = tables[c.mass + j];
    var out: vec2<f32>;
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        let m = mass * form.rhs;
        out = vec2<f32>(
            f + m * (3.0 * h1 - h2),
            u - form.combo * (7.0 / 6.0 * h1 - h2 / 3.0)
        );
    } else {
        out = vec2<f32>(f + mass * (form.rhs * h1 + h2), u - form.combo * h1);
    }
    if damped {
        var dp = 2.0 * h1 - h2;
        if cfg.integrator != INTEGRATOR_HOUBOLT {
            dp = cfg.dt * h1 + 0.5 * cfg.dt * cfg.dt * h2;
        }
        out.x = out.x + friction_damping[damping_base + j] * dp;
    }
    return out;
}

// integrate_system (system.rs): one implicit step of system `sys` in increment form, as two
// sweeps over the DOFs. The forward sweep forms each row's right-hand side, K·x and forward
// substitution from windows held in function-scope variables (rhs[k], combo[bw + k]: DOF i + k;
// fwd[k − 1]: DOF i − k substituted) and keeps only the pivoted row; the backward sweep
// finishes the solve and updates the history. Each window shifts by constant indices, all
// MAX_BANDWIDTH (3, from the Rust side) wide whatever the system's bandwidth (the slots it does
// not use are never read).
//
// With `damped` (a tridiagonal chain under the implicit friction, system.rs `lane_pivot_block`)
// each invocation factors its own matrix as it solves: the shared effective matrix plus the
// friction's slopes e (from `friction_damping` at `damping_base`) on the diagonal,
// lᵢ = A(i,i−1)/dᵢ₋₁, dᵢ = A(i,i) + eᵢ − A(i,i−1)·lᵢ, in place of the shared factor.
fn integrate_system(sys: u32, with_damper: bool, damped: bool, damping_base: u32) {
    let c = cfg.systems[sys];
    let n = c.n;
    let bw = c.bandwidth;
    let kw = bw + 1u;
    let dt = cfg.dt;
    let inv_6dt = 1.0 / (6.0 * dt);
    let form = scheme_form();
    var rhs: array<f32, MAX_BANDWIDTH + 1u>;
    var combo: array<f32, 2u * MAX_BANDWIDTH + 1u>;
    var fwd: array<f32, MAX_BANDWIDTH>;
    for (var j = 0u; j <= min(bw, n - 1u); j++) {
        let e = entry(sys, c, form, j, damped, damping_base);
        rhs[j] = e.x;
        combo[bw + j] = e.y;
    }
    var inv_prev = 0.0;
    for (var i = 0u; i < n; i++) {
        var y = rhs[0];
        // −K·combo in mul_add_lanes's order: the diagonal, then each k below and above.
        y = y + -tables[c.stiffness + i * kw] * combo[bw];
        for (var k = 1u; k <= bw; k++) {
            if i >= k {
                y = y + -tables[c.stiffness + i * kw + k] * combo[bw - k];
            }
            if i + k < n {
                y = y + -tables[c.stiffness + (i + k) * kw + k] * combo[bw + k];
            }
        }
        let is_last = i == n - 1u;
        if with_damper && is_last {
            let h1 = state[hist(sys, 1u, i)];
            let c_bit = state[at(cfg.bit_damping)];
            if cfg.integrator == INTEGRATOR_HOUBOLT {
                y = y + c_bit * (7.0 * h1 - 2.0 * state[hist(sys, 2u, i)]) * inv_6dt;
            } else {
                y = y + c_bit * h1;
            }
        }
        var inv: f32;
        if damped {
            var pivot = tables[c.effective_diagonal + i] + friction_damping[damping_base + i];
            if with_damper && is_last {
                pivot = pivot + state[at(cfg.bit_damping)] * cfg.damper_coefficient;
            }
            if i >= 1u {
                let a = tables[c.effective_lower + i];
                let li = a * inv_prev;
                pivot = pivot - a * li;
                y = y - li * fwd[0];
            }
            inv = 1.0 / pivot;
            inv_pivot[i] = inv;
            inv_prev = inv;
        } else {
            for (var k = 1u; k <= min(bw, i); k++) {
                y = y - tables[c.factor_l + i * bw + k - 1u] * fwd[k - 1u];
            }
            inv = tables[c.factor_inv_d + i];
            if with_damper && is_last {
                inv = state[at(cfg.axial_last_inv)];
            }
        }
        fwd[2] = fwd[1];
        fwd[1] = fwd[0];
        fwd[0] = y;
        pivoted[i] = y * inv;
        rhs[0] = rhs[1];
        rhs[1] = rhs[2];
        rhs[2] = rhs[3];
        combo[0] = combo[1];
        combo[1] = combo[2];
        combo[2] = combo[3];
        combo[3] = combo[4];
        combo[4] = combo[5];
        combo[5] = combo[6];
        let j = i + bw + 1u;
        if j < n {
            let e = entry(sys, c, form, j, damped, damping_base);
            rhs[bw] = e.x;
            combo[2u * bw] = e.y;
        }
    }
    // Backward substitution, then the update; back[k − 1]: DOF i + k solved.
    var back: array<f32, MAX_BANDWIDTH>;
    for (var ii = 0u; ii < n; ii++) {
        let i = n - 1u - ii;
        var x = pivoted[i];
        if damped {
            if i + 1u < n {
                x = x - tables[c.effective_lower + i + 1u] * inv_pivot[i] * back[0];
            }
        } else {
            for (var k = 1u; k <= bw; k++) {
                if i + k < n {
                    x = x - tables[c.factor_l + (i + k) * bw + k - 1u] * back[k - 1u];
                }
            }
        }
        back[2] = back[1];
        back[1] = back[0];
        back[0] = x;
        finish_dof(sys, c, i, x);
    }
}

// The update of DOF i from its increment x (system.rs `Form::update`): the history and, where
// the system keeps one, the velocity at n+1.
fn finish_dof(sys: u32, c: SystemConfig, i: u32, x: f32) {
    let dt = cfg.dt;
    let u = state[hist(sys, 0u, i)];
    // A rotating history without a velocity to give needs only u[n].
    var h1 = 0.0;
    var h2 = 0.0;
    if cfg.integrator != INTEGRATOR_HOUBOLT || c.velocity != NO_ROW {
        h1 = state[hist(sys, 1u, i)];
        h2 = state[hist(sys, 2u, i)];
    }
    var v: f32;
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        // The new Δ over Δ[n−1]; the next step's parity makes it Δ[n] and Δ[n] Δ[n−1].
        v = (11.0 * x - 7.0 * h1 + 2.0 * h2) * (1.0 / (6.0 * dt));
        state[hist(sys, 2u, i)] = x;
    } else {
        let a_new = 4.0 / (dt * dt) * (x - dt * h1) - h2;
        v = h1 + 0.5 * dt * (h2 + a_new);
        state[hist(sys, 1u, i)] = v;
        state[hist(sys, 2u, i)] = a_new;
    }
    state[hist(sys, 0u, i)] = u + x;
    if cfg.implicit_friction != 0u {
        if sys == SYS_TORSION {
            newest_increment[i].z = x;
        } else if sys == SYS_AXIAL {
            newest_increment[i].w = x;
        } else if sys == SYS_LATERAL_X && i % 2u == 0u {
            newest_increment[i / 2u].x = x;
        } else if sys == SYS_LATERAL_Z && i % 2u == 0u {
            newest_increment[i / 2u].y = x;
        }
    }
    if c.velocity != NO_ROW {
        state[at(c.velocity + i)] = v;
    }
}

// friction_correction.rs: the friction's law solved at each stiff node's new state with its
// three DOF groups' responses (NodeFriction::correction), after the solves. The lateral change
// ΔF goes on each plane's w rows (x: ΔF·nz, z: −ΔF·nx), solved with the planes' shared factor in
// private memory; the torsion's moment and the axial force with the chain's per-lane factor
// (solve_chain), moving its velocities at n+1 by β times the increments. Every change is added to
// the newest increment (u[n+1] and Δ[n+1]; Newmark's v and a by 2/Δt and 4/Δt²).
fn friction_correction() {
    let n = cfg.systems[SYS_LATERAL_X].n;
    for (var i = 0u; i < n; i++) {
        pivoted[i] = 0.0;
        inv_pivot[i] = 0.0;
    }
    let nodes = cfg.nodes * u32(range.one);
    for (var i = 0u; i < nodes; i++) {
        chain_force[i] = vec2<f32>(0.0, 0.0);
    }
    let beta = cfg.damper_coefficient;
    let vreg2 = cfg.friction_regularisation * cfg.friction_regularisation;
    let tor = cfg.systems[SYS_TORSION];
    let ax = cfg.systems[SYS_AXIAL];
    for (var j = 0u; j < cfg.cells; j++) {
        let slope = friction_slope[j];
        if slope.z > 0.0 {
            let pred = friction_predicted[j];
            let inc = newest_increment[j];
            let surface = contact_surface(j);
            let r = surface.radius_m;
            let torsion = tables[cfg.torsion_compliance + j];
            let axial = tables[cfg.axial_compliance + j];
            let delta = node_friction_correction(
                state[at(cfg.normal + j)],
                vec2<f32>(surface.friction, surface.axial_friction),
                vec2<f32>(slope.w, pred.w),
                vec2<f32>(-slope.z, -friction_damping[cfg.nodes + j]),
                vec3<f32>(r * r * torsion, tables[cfg.lateral_compliance + j], axial),
                vec3<f32>(r * inc.z, inc.x * slope.y - inc.y * slope.x, inc.w),
                vec3<f32>(pred.y, pred.x, pred.z),
                beta,
                vreg2,
            );
            pivoted[2u * j] = delta.y * slope.y;
            inv_pivot[2u * j] = -delta.y * slope.x;
            // The chains' factors hold their own slopes: what is applied is the rest.
            chain_force[j] = vec2<f32>(
                r * (delta.x * (1.0 + slope.z * (r * r * torsion))),
                delta.z * (1.0 + friction_damping[cfg.nodes + j] * axial),
            );
        }
    }
    solve_shared(SYS_LATERAL_X, &pivoted);
    solve_shared(SYS_LATERAL_X, &inv_pivot);
    for (var i = 0u; i < n; i++) {
        add_increment(SYS_LATERAL_X, i, pivoted[i]);
        add_increment(SYS_LATERAL_Z, i, inv_pivot[i]);
    }
    for (var i = 0u; i < nodes; i++) {
        pivoted[i] = chain_force[i].x;
    }
    solve_chain(SYS_TORSION, 0u, false, &pivoted);
    for (var i = 0u; i < nodes; i++) {
        add_increment(SYS_TORSION, i, pivoted[i]);
        state[at(tor.velocity + i)] = state[at(tor.velocity + i)] + beta * pivoted[i];
    }
    for (var i = 0u; i < nodes; i++) {
        pivoted[i] = chain_force[i].y;
    }
    solve_chain(SYS_AXIAL, cfg.nodes, true, &pivoted);
    for (var i = 0u; i < nodes; i++) {
        add_increment(SYS_AXIAL, i, pivoted[i]);
        state[at(ax.velocity + i)] = state[at(ax.velocity + i)] + beta * pivoted[i];
    }
}

// friction_correction.rs `solve_chain`: A·x = b in place with a chain's per-lane factor (its
// slopes e in friction_damping from damping_base, the face's damper on the axial's last DOF),
// rebuilt as integrate_system's damped sweep builds it; inv_pivot is the scratch.
fn solve_chain(sys: u32, damping_base: u32, with_damper: bool, x: ptr<private, array<f32, MAX_DOFS>>) {
    let c = cfg.systems[sys];
    // A bound the compiler cannot see: lavapipe inlines the uniform's values, and a recurrence
    // over a known short chain, unrolled, made its compile explode (tests/accumulators.rs, 8
    // cells). range.one is 1.0 in a storage buffer.
    let n = c.n * u32(range.one);
    var inv_prev = 0.0;
    for (var i = 0u; i < n; i++) {
        var pivot = tables[c.effective_diagonal + i] + friction_damping[damping_base + i];
        if with_damper && i == n - 1u {
            pivot = pivot + state[at(cfg.bit_damping)] * cfg.damper_coefficient;
        }
        var y = (*x)[i];
        if i >= 1u {
            let a = tables[c.effective_lower + i];
            let li = a * inv_prev;
            pivot = pivot - a * li;
            y = y - li * (*x)[i - 1u];
        }
        (*x)[i] = y;
        inv_prev = 1.0 / pivot;
        inv_pivot[i] = inv_prev;
    }
    for (var ii = 0u; ii < n; ii++) {
        let i = n - 1u - ii;
        let inv = inv_pivot[i];
        var v = (*x)[i] * inv;
        if i + 1u < n {
            v = v - tables[c.effective_lower + i + 1u] * inv * (*x)[i + 1u];
        }
        (*x)[i] = v;
    }
}

// NodeFriction::correction: the force changes (torsion, lateral, axial) that make a node's
// friction the law's at its new slips; the arguments in NodeFriction's order.
fn node_friction_correction(
    normal: f32,
    friction: vec2<f32>,
    predicted_speed: vec2<f32>,
    own_slope: vec2<f32>,
    compliance: vec3<f32>,
    solved: vec3<f32>,
    predicted: vec3<f32>,
    beta: f32,
    vreg2: f32,
) -> vec3<f32> {
    let mu = friction.x;
    let mu_axial = friction.y;
    let s_p = predicted_speed.x;
    let va_p = predicted_speed.y;
    let inv_p = 1.0 / sqrt(s_p * s_p + va_p * va_p + vreg2);
    let fs_p = -mu * normal * s_p * inv_p;
    let fa_p = -mu_axial * normal * va_p * inv_p;
    let used = vec3<f32>(
        fs_p + own_slope.x * (solved.x - predicted.x),
        fs_p,
        fa_p + own_slope.y * (solved.z - predicted.z),
    );
    let free_s = s_p + beta * (solved.x + solved.y - compliance.x * used.x
        - compliance.y * used.y - predicted.x - predicted.y);
    let free_a = va_p + beta * (solved.z - compliance.z * used.z - predicted.z);
    let d_s = beta * normal * mu * (compliance.x + compliance.y);
    let d_a = beta * normal * mu_axial * compliance.z;
    let excess = sqrt(free_s * free_s + free_a * free_a) - max(d_s, d_a);
    var speed = sqrt(vreg2 + max(excess, 0.0) * max(excess, 0.0));
    // The bound opaque to the compiler, as solve_chain's.
    for (var k = 0u; k < SPEED_ITERATIONS * u32(range.one); k++) {
        let ps = 1.0 / (speed + d_s);
        let pa = 1.0 / (speed + d_a);
        let inv = 1.0 / speed;
        let ts = free_s * free_s * ps * ps;
        let ta = free_a * free_a * pa * pa;
        let tr = vreg2 * inv * inv;
        let residual = 1.0 - ts - ta - tr;
        let slope = 2.0 * (ts * ps + ta * pa + tr * inv);
        speed = speed - residual / slope;
    }
    let f_s = -mu * normal * free_s / (speed + d_s);
    let f_a = -mu_axial * normal * free_a / (speed + d_a);
    return vec3<f32>(f_s - used.x, f_s - used.y, f_a - used.z);
}

// A·x = b in place with system `sys`'s shared factor (banded.rs `solve_lanes`, its order).
fn solve_shared(sys: u32, x: ptr<private, array<f32, MAX_DOFS>>) {
    let c = cfg.systems[sys];
    let n = c.n;
    let bw = c.bandwidth;
    for (var i = 1u; i < n; i++) {
        for (var k = 1u; k <= min(bw, i); k++) {
            (*x)[i] = (*x)[i] - tables[c.factor_l + i * bw + k - 1u] * (*x)[i - k];
        }
    }
    for (var i = 0u; i < n; i++) {
        (*x)[i] = (*x)[i] * tables[c.factor_inv_d + i];
    }
    for (var ii = 1u; ii < n; ii++) {
        let i = n - 1u - ii;
        for (var k = 1u; k <= min(bw, n - 1u - i); k++) {
            (*x)[i] = (*x)[i] - tables[c.factor_l + (i + k) * bw + k - 1u] * (*x)[i + k];
        }
    }
}

// δ more on DOF i's newest increment (system.rs `add_increment`).
fn add_increment(sys: u32, i: u32, delta: f32) {
    state[hist(sys, 0u, i)] = state[hist(sys, 0u, i)] + delta;
    if cfg.integrator == INTEGRATOR_HOUBOLT {
        // finish_dof wrote this step's increment into logical slot 2.
        state[hist(sys, 2u, i)] = state[hist(sys, 2u, i)] + delta;
    } else {
        let dt = cfg.dt;
        state[hist(sys, 1u, i)] = state[hist(sys, 1u, i)] + 2.0 / dt * delta;
        state[hist(sys, 2u, i)] = state[hist(sys, 2u, i)] + 4.0 / (dt * dt) * delta;
    }
}

fn acc_max(slot: u32, v: f32) {
    state[at(cfg.acc + slot)] = max(state[at(cfg.acc + slot)], v);
}

fn acc_add(slot: u32, v: f32) {
    state[at(cfg.acc + slot)] = state[at(cfg.acc + slot)] + v;
}

// Measure point p: (node, weight, nearest) from the tables.
fn measure_point(p: u32) -> vec3<f32> {
    let m = cfg.measure + 3u * p;
    return vec3<f32>(tables[m], tables[m + 1u], tables[m + 2u]);
}

// This lane's lateral displacement (history slot 0) at a measure point between `node` and
// `node + 1`.
fn lerp_lateral(sys: u32, node: u32, weight: f32) -> f32 {
    let a = state[hist(sys, 0u, 2u * node)];
    let b = state[hist(sys, 0u, 2u * (node + 1u))];
    return a + weight * (b - a);
}

// A measure point's lateral (x, z) offset from its static position.
fn lateral_offset(node: u32, weight: f32) -> vec2<f32> {
    return vec2<f32>(
        lerp_lateral(SYS_LATERAL_X, node, weight),
        lerp_lateral(SYS_LATERAL_Z, node, weight)
    );
}

// sqrt(x² + z²) written out as the CPU computes it (WGSL's length() may round differently).
fn length_of(v: vec2<f32>) -> f32 {
    return sqrt(v.x * v.x + v.y * v.y);
}

// The axial vibration velocity at a measure point: physical speed less the nominal feed.
fn axial_vibration(d: vec4<f32>, node: u32, weight: f32) -> f32 {
    let vel = cfg.systems[SYS_AXIAL].velocity;
    let w0 = ip.bit_weight_n;
    let v0 = state[at(vel + node)] - d.y * w0 * tables[cfg.axial_green + node];
    let v1 = state[at(vel + node + 1u)] - d.y * w0 * tables[cfg.axial_green + node + 1u];
    return v0 + weight * (v1 - v0);
}

fn bit_speed_ratio(d: vec4<f32>) -> f32 {
    let bit = cfg.nodes - 1u;
    let omega_bit = d.x * cfg.omega - d.y * ip.bit_torque_n_m * tables[cfg.torsion_green + bit]
        + state[at(cfg.systems[SYS_TORSION].velocity + bit)];
    return omega_bit / cfg.omega;
}

fn observe(d: vec4<f32>, count: f32) {
    let g = cfg.points * SLOT_PER_POINT;
    // Anywhere on the rod first, then each measure point, then the bit: the CPU's order.
    var any = state[at(cfg.acc + g + SLOT_RADIUS_ANY_MAX)];
    var pen = state[at(cfg.acc + g + SLOT_PENETRATION_MAX)];
    // The largest radius as the root of the largest square: one root, not one per cell (the
    // CPU's rod_sums_block).
    var largest_square = 0.0;
    for (var i = 0u; i < cfg.cells; i++) {
        let x = state[hist(SYS_LATERAL_X, 0u, 2u * i)];
        let dz = state[hist(SYS_LATERAL_Z, 0u, 2u * i)];
        largest_square = max(largest_square, x * x + dz * dz);
    }
    any = max(any, sqrt(largest_square));
    // The step's worst penetration is the cells' maximum (a NaN never gets here: it diverged).
    pen = max(pen, worst_penetration);
    let friction = rod_friction;
    let normal = rod_normal;
    state[at(cfg.acc + g + SLOT_RADIUS_ANY_MAX)] = any;
    state[at(cfg.acc + g + SLOT_PENETRATION_MAX)] = pen;
    for (var p = 0u; p < cfg.points; p++) {
        let m = measure_point(p);
        let node = u32(m.x);
        let wt = m.y;
        let offset = lateral_offset(node, wt);
        let radius = length_of(offset);
        let base = p * SLOT_PER_POINT;
        acc_max(base + SLOT_RADIUS_MAX, radius);
        let mean = state[at(cfg.acc + base + SLOT_RADIUS_MEAN)];
        let delta = radius - mean;
        let mean_new = compensated_add(base + SLOT_RADIUS_MEAN, base + SLOT_RADIUS_MEAN_LOST, delta / count);
        compensated_add(base + SLOT_RADIUS_M2, base + SLOT_RADIUS_M2_LOST, delta * (radius - mean_new));
        let v = axial_vibration(d, node, wt);
        acc_max(base + SLOT_AXIAL_PEAK, abs(v));
        let last = state[at(cfg.acc + base + SLOT_AXIAL_LAST)];
        if count > 1.0 && v * last < 0.0 {
            acc_add(base + SLOT_AXIAL_CROSSINGS, 1.0);
        }
        state[at(cfg.acc + base + SLOT_AXIAL_LAST)] = v;
        let normal_force = state[at(cfg.normal + u32(m.z))];
        let touching = normal_force > 0.0;
        let was = state[at(cfg.acc + base + SLOT_IN_CONTACT)] > 0.0;
        // The first observed step sets the contact state without counting an impact.
        if touching && !was && count > 1.0 {
            acc_add(base + SLOT_IMPACTS, 1.0);
        }
        if touching {
            acc_add(base + SLOT_CONTACT_STEPS, 1.0);
        }
        state[at(cfg.acc + base + SLOT_IN_CONTACT)] = select(0.0, 1.0, touching);
        acc_max(base + SLOT_NORMAL_PEAK, normal_force);
    }
    let ratio = bit_speed_ratio(d);
    let mean = state[at(cfg.acc + g + SLOT_SPEED_MEAN)];
    let delta = ratio - mean;
    let mean_new = compensated_add(g + SLOT_SPEED_MEAN, g + SLOT_SPEED_MEAN_LOST, delta / count);
    compensated_add(g + SLOT_SPEED_M2, g + SLOT_SPEED_M2_LOST, delta * (ratio - mean_new));
    state[at(cfg.acc + g + SLOT_SPEED_MIN)] = min(state[at(cfg.acc + g + SLOT_SPEED_MIN)], ratio);
    if state[at(cfg.bouncing)] > 0.0 {
        acc_add(g + SLOT_BOUNCE_STEPS, 1.0);
    }
    acc_mean(g + SLOT_FRICTION_MEAN, g + SLOT_FRICTION_MEAN_LOST, friction, count);
    acc_mean(g + SLOT_NORMAL_SUM_MEAN, g + SLOT_NORMAL_SUM_MEAN_LOST, normal, count);
    let bit_w = 2u * (cfg.nodes - 1u);
    acc_mean(g + SLOT_BIT_OFFSET_X_MEAN, g + SLOT_BIT_OFFSET_X_MEAN_LOST, state[hist(SYS_LATERAL_X, 0u, bit_w)], count);
    acc_mean(g + SLOT_BIT_OFFSET_Z_MEAN, g + SLOT_BIT_OFFSET_Z_MEAN_LOST, state[hist(SYS_LATERAL_Z, 0u, bit_w)], count);
    acc_mean(g + SLOT_BIT_TILT_X_MEAN, g + SLOT_BIT_TILT_X_MEAN_LOST, state[hist(SYS_LATERAL_X, 0u, bit_w + 1u)], count);
    acc_mean(g + SLOT_BIT_TILT_Z_MEAN, g + SLOT_BIT_TILT_Z_MEAN_LOST, state[hist(SYS_LATERAL_Z, 0u, bit_w + 1u)], count);
}

// A running mean, compensated: mean += (x − mean)/count.
fn acc_mean(slot: u32, lost: u32, x: f32, count: f32) {
    let mean = state[at(cfg.acc + slot)];
    compensated_add(slot, lost, (x - mean) / count);
}

// observe.rs `compensated_add` (Kahan) on the accumulator pair (slot, lost); returns the new sum.
fn compensated_add(slot: u32, lost: u32, x: f32) -> f32 {
    let sum = state[at(cfg.acc + slot)];
    let y = x - state[at(cfg.acc + lost)];
    // Times an opaque 1.0, so that no compiler folds (t − sum) − y to zero.
    let t = (sum + y) * range.one;
    state[at(cfg.acc + lost)] = (t - sum) - y;
    state[at(cfg.acc + slot)] = t;
    return t;
}

// simulate.rs `sample_of` for lane 0.
fn record_sample(d: vec4<f32>, next: u32) {
    let stride = 4u * cfg.points + 1u;
    let base = (next / cfg.series_every - 1u - range.series_base) * stride;
    for (var p = 0u; p < cfg.points; p++) {
        let m = measure_point(p);
        let node = u32(m.x);
        let wt = m.y;
        let offset = lateral_offset(node, wt);
        let z0 = state[at(cfg.static_lateral + 2u * node)];
        let z1 = state[at(cfg.static_lateral + 2u * (node + 1u))];
        series[base + 4u * p] = offset.x;
        series[base + 4u * p + 1u] = z0 + wt * (z1 - z0) + offset.y;
        series[base + 4u * p + 2u] = length_of(offset);
        series[base + 4u * p + 3u] = axial_vibration(d, node, wt);
    }
    series[base + 4u * cfg.points] = bit_speed_ratio(d);
}
