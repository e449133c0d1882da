//! Shaders validate with naga (no device needed), and every Pod struct the device reads has the
//! size and field offsets of its WGSL twin.

use auger::backend::gpu::{layout, shaders};

#[test]
fn every_shader_parses_and_validates() {
    for (name, source) in shaders::modules() {
        if let Err(e) = shaders::validate(&source) {
            panic!("{name} does not validate:\n{e}");
        }
    }
}

#[test]
fn pod_structs_match_their_wgsl_twins() {
    let module = shaders::validate(&shaders::step_source()).expect("step module validates");
    let mut layouter = naga::proc::Layouter::default();
    layouter
        .update(module.to_ctx())
        .expect("layout of the step module");
    for (name, size, fields) in layout::device_structs() {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("struct {name} not in the WGSL"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct in the WGSL");
        };
        assert_eq!(*span as usize, size, "{name}: WGSL size vs Rust size_of");
        assert_eq!(
            layouter[handle].size as usize, size,
            "{name}: naga layout size"
        );
        let wgsl: Vec<(String, usize)> = members
            .iter()
            .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
            .collect();
        let rust: Vec<(String, usize)> = fields.iter().map(|(f, o)| (f.to_string(), *o)).collect();
        assert_eq!(wgsl, rust, "{name}: field names and offsets, WGSL vs Rust");
    }
}

#[test]
fn a_broken_shader_is_rejected() {
    // The validator is not vacuous: a type error in the step kernel is caught.
    let broken = shaders::step_source().replace("let s_ddot = d.z;", "let s_ddot = d.z + 1u;");
    assert!(shaders::validate(&broken).is_err());
}
