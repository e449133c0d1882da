// The structs the host uploads, twins of the #[repr(C)] Pod structs in src/model/instance.rs and
// src/backend/gpu/layout.rs; tests/gpu_shaders.rs checks every name, offset and type with naga.

struct InstanceParams {
    bit_weight_n: f32,
    bit_torque_n_m: f32,
    bit_damping_n_s_per_m: f32,
    wall_clearance_m: f32,
    wall_stiffness_n_per_m: f32,
    wall_damping_n_s_per_m: f32,
    wall_yield_m: f32,
    wall_friction: f32,
    axial_friction: f32,
    stabilizer_clearance_m: f32,
    stabilizer_stiffness_n_per_m: f32,
    stabilizer_damping_n_s_per_m: f32,
    stabilizer_friction: f32,
    perturbation_std: f32,
    perturbation_decay: f32,
    perturbation_knot_steps: u32,
    seed_lo: u32,
    seed_hi: u32,
    instance: u32,
    stabilizer_mask: array<u32, 4>,
}

// One linear system: where its tables (offsets into `tables`) and its state (rows of `state`)
// live.
struct SystemConfig {
    n: u32,
    bandwidth: u32,
    mass: u32,
    stiffness: u32,
    factor_l: u32,
    factor_inv_d: u32,
    history: u32,
    force: u32,
    velocity: u32,
    force_stride: u32,
    effective_diagonal: u32,
    effective_lower: u32,
}

struct StepConfig {
    systems: array<SystemConfig, 4>,
    lanes: u32,
    active_lanes: u32,
    settle_steps: u32,
    cells: u32,
    nodes: u32,
    picks: u32,
    points: u32,
    integrator: u32,
    series_every: u32,
    torsion_green: u32,
    axial_green: u32,
    pick_radius: u32,
    pick_cos0: u32,
    pick_sin0: u32,
    measure: u32,
    xi_prev: u32,
    xi_next: u32,
    static_lateral: u32,
    static_reaction: u32,
    static_offset_x: u32,
    static_reaction_x: u32,
    bit_damping: u32,
    axial_last_inv: u32,
    bit_speed_pred: u32,
    normal: u32,
    bouncing: u32,
    acc: u32,
    static_shape: u32,
    axial_spring: u32,
    geometric_unit: u32,
    geometric: u32,
    dt: f32,
    damping: f32,
    omega: f32,
    feed: f32,
    rod_radius: f32,
    stabilizer_radius: f32,
    friction_regularisation: f32,
    inv_radius_sum: f32,
    radial_ratio: f32,
    implicit_friction: u32,
    damper_coefficient: f32,
    lateral_compliance: u32,
    torsion_compliance: u32,
    axial_compliance: u32,
    // Bit k: node k is a measure point's nearest node (layout.rs `observed_mask`).
    observed_mask: vec4<u32>,
    // Rod nodes 0..outside_nodes stand outside the hole: no wall (layout.rs `outside_nodes`).
    outside_nodes: u32,
}

// What changes between dispatches. It lives in a storage buffer, not in the uniform: lavapipe
// compiles a shader variant for each new set of uniform values its loops and branches read
// ("inlined uniforms"), which made every dispatch a recompilation (about 0.13 s each).
struct DispatchRange {
    step_begin: u32,
    step_count: u32,
    series_base: u32,
    // 1.0, opaque to the compiler (the Kahan sums' guard: observe.rs `compensated_add`).
    one: f32,
}
