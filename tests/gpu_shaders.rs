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
        let wgsl: Vec<(String, usize, String)> = members
            .iter()
            .map(|m| {
                (
                    m.name.clone().unwrap_or_default(),
                    m.offset as usize,
                    rust_spelling(&module, m.ty),
                )
            })
            .collect();
        let rust: Vec<(String, usize, String)> = fields
            .iter()
            .map(|(f, o, t)| (f.to_string(), *o, without_paths(t)))
            .collect();
        assert_eq!(
            wgsl, rust,
            "{name}: field names, offsets and types, WGSL vs Rust"
        );
    }
}

/// `[auger::backend::gpu::layout::SystemConfig; 4]` as `[SystemConfig; 4]`.
fn without_paths(rust_type: &str) -> String {
    let mut out = String::new();
    let mut word = String::new();
    let mut chars = rust_type.chars().peekable();
    while let Some(c) = chars.next() {
        if c == ':' && chars.peek() == Some(&':') {
            chars.next();
            word.clear();
        } else if c.is_alphanumeric() || c == '_' {
            word.push(c);
        } else {
            out.push_str(&word);
            word.clear();
            out.push(c);
        }
    }
    out + &word
}

/// A WGSL type as the Rust twin spells it: f32, u32, and `[T; N]` for vecN<T> and array<T, N>.
fn rust_spelling(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (naga::ScalarKind::Float, 4) => "f32".to_string(),
        (naga::ScalarKind::Uint, 4) => "u32".to_string(),
        (naga::ScalarKind::Sint, 4) => "i32".to_string(),
        other => format!("{other:?}"),
    };
    match &module.types[ty].inner {
        naga::TypeInner::Scalar(s) => scalar(*s),
        naga::TypeInner::Vector { size, scalar: s } => format!("[{}; {}]", scalar(*s), *size as u8),
        naga::TypeInner::Array {
            base,
            size: naga::ArraySize::Constant(n),
            ..
        } => format!("[{}; {n}]", rust_spelling(module, *base)),
        naga::TypeInner::Struct { .. } => module.types[ty].name.clone().unwrap_or_default(),
        other => format!("{other:?}"),
    }
}

#[test]
fn a_swapped_field_type_would_be_caught() {
    // The comparison is not vacuous: u32 and f32 have the same size and offset, and differ.
    let module = shaders::validate(&shaders::step_source()).expect("step module validates");
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("InstanceParams"))
        .unwrap();
    let naga::TypeInner::Struct { members, .. } = &ty.inner else {
        unreachable!()
    };
    let knot = members
        .iter()
        .find(|m| m.name.as_deref() == Some("perturbation_knot_steps"))
        .unwrap();
    let decay = members
        .iter()
        .find(|m| m.name.as_deref() == Some("perturbation_decay"))
        .unwrap();
    assert_eq!(rust_spelling(&module, knot.ty), "u32");
    assert_eq!(rust_spelling(&module, decay.ty), "f32");
}

#[test]
fn a_broken_shader_is_rejected() {
    // The validator is not vacuous: a type error in the step kernel is caught.
    let broken = shaders::step_source().replace("let s_ddot = d.z;", "let s_ddot = d.z + 1u;");
    assert!(shaders::validate(&broken).is_err());
}
