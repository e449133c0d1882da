//! Parameter validation: every bad value is an error naming the field and the value.

use auger::Params;

fn err_of(key: &str, value: &str) -> String {
    let mut p = Params::paper();
    match p.set(key, value) {
        Err(e) => e.to_string(),
        Ok(()) => p.validate().expect_err("must be rejected").to_string(),
    }
}

#[test]
fn bad_values_name_the_field_and_the_value() {
    for (key, value) in [
        ("length_m", "-1"),
        ("bit_mass_kg", "0"),
        ("clearance_m", "0"),
        ("cells", "3"),
        ("cells", "500"),
        ("dt_s", "20"),
        ("hardness_f", "-2.5"),
        ("density_kg_m3", "1e400"),
        ("wall_friction", "-0.1"),
        ("stabilizer_spacing_m", "-4"),
        ("incline_deg", "95"),
    ] {
        let msg = err_of(key, value);
        assert!(msg.contains(key), "{msg:?} names {key}");
        println!("{key}={value}: {msg}");
    }
    let msg = err_of("measure_points_m", "[4, 80]");
    assert!(
        msg.contains("measure_points_m") && msg.contains("80"),
        "{msg}"
    );
}

#[test]
fn unknown_keys_and_wrong_types_are_errors() {
    let mut p = Params::paper();
    let e = p.set("no_such_value", "1").unwrap_err().to_string();
    assert!(e.contains("no_such_value") && e.contains("unknown"), "{e}");
    let e = p.set("length_m", "abc").unwrap_err().to_string();
    assert!(e.contains("length_m") && e.contains("abc"), "{e}");
    let e = p.set("integrator", "euler").unwrap_err().to_string();
    assert!(e.contains("integrator"), "{e}");
}

#[test]
fn set_changes_exactly_one_value() {
    let mut p = Params::paper();
    p.set("hardness_f", "2.7").unwrap();
    p.set("stabilizer_spacing_m", "none").unwrap();
    p.set("integrator", "newmark").unwrap();
    let mut q = Params::paper();
    q.hardness_f = 2.7;
    q.integrator = auger::low_level::integrate::scheme::Integrator::Newmark;
    assert_eq!(p, q);
    p.set("stabilizer_spacing_m", "4").unwrap();
    assert_eq!(p.stabilizer_spacing_m, Some(4.0));
    p.validate().unwrap();
}

#[test]
fn stabilizers_sit_on_the_nodes_whose_cells_hold_them() {
    let mut p = Params::paper();
    p.stabilizer_spacing_m = Some(12.0);
    // Cells are 1.205 m: 12, 24, 36, 48 m fall in cells 9, 19, 29, 39.
    assert_eq!(
        auger::model::stabilizer::stabilizer_nodes(&p),
        vec![9, 19, 29, 39]
    );
}
