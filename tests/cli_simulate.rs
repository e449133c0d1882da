//! `auger simulate` end to end: outputs, JSON names, and bad input.

mod common;

use common::auger;

#[test]
fn simulate_writes_timeseries_summary_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = auger()
        .args([
            "simulate",
            "--hardness",
            "3.7",
            "--duration",
            "2",
            "--spacing",
            "8",
            "--seed",
            "7",
            "--backend",
            "cpu",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_ok(&out);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    for key in [
        "measure_points_m",
        "max_radius_mm",
        "mean_radius_mm",
        "radius_variance_mm2",
        "peak_axial_velocity_mm_s",
        "axial_frequency_hz",
        "impacts",
        "contact_fraction",
    ] {
        assert_eq!(summary[key].as_array().unwrap().len(), 5, "{key}");
    }
    assert_eq!(summary["parameters"]["hardness_f"], 3.7);
    // What reruns this case: the seed and the backend it ran on.
    assert_eq!(summary["seed"], 7);
    assert_eq!(summary["backend"], "cpu");
    assert!(summary["device"].as_str().unwrap().starts_with("CPU"));
    assert_eq!(summary["parameters"]["stabilizer_spacing_m"], 8.0);
    for key in ["a_mm", "b_per_m", "r2"] {
        assert!(summary["fit"][key].is_number(), "fit.{key}");
    }
    let csv = std::fs::read_to_string(dir.path().join("timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("time_s,p1_x_mm,p1_z_mm,p1_radius_mm,p1_axial_velocity_mm_s"));
    assert!(csv.lines().count() > 300);
    for svg in ["trails.svg", "radius_depth.svg"] {
        assert!(std::fs::read_to_string(dir.path().join(svg))
            .unwrap()
            .contains("<svg"));
    }
}

#[test]
fn bad_input_fails_with_one_line_naming_the_field_and_writes_nothing() {
    for args in [
        vec!["--hardness=-1"],
        vec!["--set", "cells=2"],
        vec!["--set", "bogus=1"],
        vec!["--spacing", "abc"],
        vec!["--dt", "nan"],
        vec!["--set", "clearance_m"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = auger()
            .arg("simulate")
            .args(&args)
            .arg("--out")
            .arg(dir.path())
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} must fail");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.starts_with("error: invalid"), "{err}");
        assert!(!dir.path().join("summary.json").exists());
        println!("{args:?}: {}", err.trim());
    }
}
