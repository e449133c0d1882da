//! The WGSL sources: the files in shaders/ with the constants generated from the Rust side
//! prepended, so slot numbers, system indices and stream bases have one source.

use crate::backend::gpu::layout::{
    integrator_code, NO_ROW, SYS_AXIAL, SYS_LATERAL_X, SYS_LATERAL_Z, SYS_TORSION,
};
use crate::integrate::scheme::Integrator;
use crate::integrate::system::MAX_BANDWIDTH;
use crate::model::params::BitLaw;
use crate::observe::slot;
use crate::rng::stream;

pub const TYPES: &str = include_str!("../../../shaders/types.wgsl");
pub const RNG: &str = include_str!("../../../shaders/rng.wgsl");
pub const STEP: &str = include_str!("../../../shaders/step.wgsl");
pub const RNG_CHECK: &str = include_str!("../../../shaders/rng_check.wgsl");
pub const ROCK_SURFACE: &str = include_str!("../../../shaders/rock_surface.wgsl");

// step.wgsl's window shifts are written out for this width.
const _: () = assert!(MAX_BANDWIDTH == 3);

/// The longest system any rod may have: the beam of the finest rod, two DOFs per node.
pub const MAX_DOFS: u32 = 2 * (crate::model::params::MAX_CELLS + 1);

/// Invocations per workgroup of the generator check kernel, and of the step kernel untuned
/// (`tuning::GpuTuning` sets the step's).
pub const WORKGROUP_SIZE: u32 = 64;

/// The constants every kernel shares, as WGSL, with the step kernel's workgroup size.
pub fn constants(workgroup_size: u32) -> String {
    let consts: &[(&str, u32)] = &[
        ("WORKGROUP_SIZE", workgroup_size),
        ("SYS_TORSION", SYS_TORSION),
        ("SYS_AXIAL", SYS_AXIAL),
        ("SYS_LATERAL_X", SYS_LATERAL_X),
        ("SYS_LATERAL_Z", SYS_LATERAL_Z),
        ("INTEGRATOR_HOUBOLT", integrator_code(Integrator::Houbolt)),
        ("BIT_LAW_DEPTH_OF_CUT", BitLaw::DepthOfCut.code()),
        ("BIT_LAW_PRESCRIBED", BitLaw::Prescribed.code()),
        ("BIT_LAW_RATE", BitLaw::Rate.code()),
        ("NO_ROW", NO_ROW),
        ("MAX_DOFS", MAX_DOFS),
        ("MAX_NODES", MAX_DOFS / 2),
        ("MAX_BANDWIDTH", MAX_BANDWIDTH as u32),
        ("STREAM_PICK_BASE", stream::PICK_BASE),
        ("SLOT_RADIUS_MAX", slot::RADIUS_MAX as u32),
        ("SLOT_RADIUS_MEAN", slot::RADIUS_MEAN as u32),
        ("SLOT_RADIUS_M2", slot::RADIUS_M2 as u32),
        ("SLOT_AXIAL_PEAK", slot::AXIAL_PEAK as u32),
        ("SLOT_AXIAL_LAST", slot::AXIAL_LAST as u32),
        ("SLOT_AXIAL_CROSSINGS", slot::AXIAL_CROSSINGS as u32),
        ("SLOT_IMPACTS", slot::IMPACTS as u32),
        ("SLOT_CONTACT_STEPS", slot::CONTACT_STEPS as u32),
        ("SLOT_IN_CONTACT", slot::IN_CONTACT as u32),
        ("SLOT_NORMAL_PEAK", slot::NORMAL_PEAK as u32),
        ("SLOT_RADIUS_MEAN_LOST", slot::RADIUS_MEAN_LOST as u32),
        ("SLOT_RADIUS_M2_LOST", slot::RADIUS_M2_LOST as u32),
        ("SLOT_PER_POINT", slot::PER_POINT as u32),
        ("SLOT_RADIUS_ANY_MAX", slot::RADIUS_ANY_MAX as u32),
        ("SLOT_PENETRATION_MAX", slot::PENETRATION_MAX as u32),
        ("SLOT_SPEED_MEAN", slot::SPEED_MEAN as u32),
        ("SLOT_SPEED_M2", slot::SPEED_M2 as u32),
        ("SLOT_SPEED_MIN", slot::SPEED_MIN as u32),
        ("SLOT_BOUNCE_STEPS", slot::BOUNCE_STEPS as u32),
        ("SLOT_FRICTION_MEAN", slot::FRICTION_MEAN as u32),
        ("SLOT_NORMAL_SUM_MEAN", slot::NORMAL_SUM_MEAN as u32),
        ("SLOT_BIT_OFFSET_X_MEAN", slot::BIT_OFFSET_X_MEAN as u32),
        ("SLOT_BIT_OFFSET_Z_MEAN", slot::BIT_OFFSET_Z_MEAN as u32),
        ("SLOT_BIT_TILT_X_MEAN", slot::BIT_TILT_X_MEAN as u32),
        ("SLOT_BIT_TILT_Z_MEAN", slot::BIT_TILT_Z_MEAN as u32),
        ("SLOT_DIVERGED_STEP", slot::DIVERGED_STEP as u32),
        ("SLOT_SPEED_MEAN_LOST", slot::SPEED_MEAN_LOST as u32),
        ("SLOT_SPEED_M2_LOST", slot::SPEED_M2_LOST as u32),
        ("SLOT_FRICTION_MEAN_LOST", slot::FRICTION_MEAN_LOST as u32),
        (
            "SLOT_NORMAL_SUM_MEAN_LOST",
            slot::NORMAL_SUM_MEAN_LOST as u32,
        ),
        (
            "SLOT_BIT_OFFSET_X_MEAN_LOST",
            slot::BIT_OFFSET_X_MEAN_LOST as u32,
        ),
        (
            "SLOT_BIT_OFFSET_Z_MEAN_LOST",
            slot::BIT_OFFSET_Z_MEAN_LOST as u32,
        ),
        (
            "SLOT_BIT_TILT_X_MEAN_LOST",
            slot::BIT_TILT_X_MEAN_LOST as u32,
        ),
        (
            "SLOT_BIT_TILT_Z_MEAN_LOST",
            slot::BIT_TILT_Z_MEAN_LOST as u32,
        ),
    ];
    let mut out: String = consts
        .iter()
        .map(|(name, v)| format!("const {name}: u32 = {v}u;\n"))
        .collect();
    // The CPU contact pass's R::min_positive_value(), bit for bit.
    out.push_str(&format!("const TINY: f32 = {:e};\n", f32::MIN_POSITIVE));
    out.push_str(&format!(
        "const DIVERGENCE_YIELD_MULTIPLE: f32 = {:?};\n",
        crate::observe::DIVERGENCE_YIELD_MULTIPLE as f32
    ));
    out.push_str(&format!(
        "const STIFF_SLOPE: f32 = {:?};\n",
        crate::backend::cpu::batch::friction_correction::STIFF_SLOPE as f32
    ));
    out.push_str(&format!(
        "const SPEED_ITERATIONS: u32 = {}u;\n",
        crate::backend::cpu::batch::friction_correction::SPEED_ITERATIONS
    ));
    out
}

/// The step kernel's full source (entry point `run_steps`) at the untuned workgroup size.
pub fn step_source() -> String {
    step_source_for(WORKGROUP_SIZE)
}

/// The step kernel's full source with `workgroup_size` invocations per workgroup.
pub fn step_source_for(workgroup_size: u32) -> String {
    format!(
        "{}\n{TYPES}\n{RNG}\n{ROCK_SURFACE}\n{STEP}",
        constants(workgroup_size)
    )
}

/// The generator check kernel's full source (entry point `rng_check`), with the workgroup
/// size its host dispatches by.
pub fn rng_check_source() -> String {
    format!("const WORKGROUP_SIZE: u32 = {WORKGROUP_SIZE}u;\n{RNG}\n{RNG_CHECK}")
}

/// Every module the engine compiles, by name, for validation.
pub fn modules() -> Vec<(&'static str, String)> {
    vec![
        ("types.wgsl", TYPES.to_string()),
        ("rng.wgsl", RNG.to_string()),
        (
            "step (constants + types + rng + rock_surface + step.wgsl)",
            step_source(),
        ),
        ("rng_check (rng + rng_check.wgsl)", rng_check_source()),
    ]
}

/// Parses and validates a WGSL module with naga, as wgpu would, without a device.
pub fn validate(source: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string(source))?;
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&module)
    .map_err(|e| e.emit_to_string(source))?;
    Ok(module)
}
