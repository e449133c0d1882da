//! What a sweep reports per rod and per study: the spacing study per combination of the other
//! grid axes, and a drawn hardness reported per rod, not as the preset's.

mod common;

use common::{assert_ok, json, run_sweep};

#[test]
fn the_spacing_study_is_per_combination_of_the_other_grid_axes() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"
[sweep]
instances = 2
[overrides]
duration_s = 0.6
settle_s = 0.2
[grid]
hardness_f = [4.65]
stabilizer_spacing_m = [8.0, "none"]
wall_friction = [0.2, 0.3]
[spacing_study]
radius_limit_mm = 500.0
target_probability = 0.5
"#;
    let out = dir.path().join("s");
    let o = run_sweep(text, &out);
    assert_ok(&o);
    let v = json(&out.join("results.json"));
    let studies = v["spacing_study"].as_array().unwrap();
    assert_eq!(studies.len(), 2, "one study per wall_friction level");
    for (s, mu) in studies.iter().zip([0.2, 0.3]) {
        assert_eq!(s["grid"]["wall_friction"], mu);
        assert_eq!(s["spacings_m"], serde_json::json!([8.0, "none"]));
        // Nothing exceeds 500 mm: no stabilizers needed, distinct from "nothing qualifies".
        assert_eq!(s["recommended_spacing_m"], "none");
        assert_eq!(s["recommendation"], "no stabilizers needed");
    }
}

#[test]
fn a_drawn_hardness_is_reported_per_rod_not_as_the_presets() {
    let dir = tempfile::tempdir().unwrap();
    let text = r#"
[sweep]
instances = 3
[overrides]
duration_s = 0.6
settle_s = 0.2
[grid]
stabilizer_spacing_m = [8.0, "none"]
[random.hardness_f]
dist = "uniform"
low = 2.5
high = 3.0
"#;
    let out = dir.path().join("s");
    assert_ok(&run_sweep(text, &out));
    let v = json(&out.join("results.json"));
    for g in v["groups"].as_array().unwrap() {
        assert!(
            g["hardness_f"].is_null(),
            "the preset's 4.65 is not what ran: {g}"
        );
    }
    assert!(v["spacing_study"][0]["hardness_f"].is_null());
    let csv = std::fs::read_to_string(out.join("instances.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let columns: Vec<usize> = (0..header.len())
        .filter(|&i| header[i] == "hardness_f")
        .collect();
    assert_eq!(columns.len(), 1, "one hardness column: {header:?}");
    for row in csv.lines().skip(1) {
        let f: f64 = row.split(',').nth(columns[0]).unwrap().parse().unwrap();
        assert!((2.5..=3.0).contains(&f), "drawn hardness {f}");
    }
}
