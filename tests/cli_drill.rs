//! `auger drill-ahead` end to end: a calibration in, the trade-off out (drill.json, drill.md,
//! the figure), and bad input refused by name with nothing left that looks like a result.

mod common;

use std::path::Path;

use common::{assert_ok, auger, failure_text};

/// A calibration as `auger calibrate` writes it (values of its quick run).
fn calibration(dir: &Path) -> std::path::PathBuf {
    let path = dir.join("calibration.json");
    std::fs::write(&path, common::quick_calibration().to_string()).unwrap();
    path
}

/// `auger drill-ahead --backend cpu --calibration CAL --out OUT EXTRA...`.
fn drill_ahead(cal: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    auger()
        .args(["drill-ahead", "--backend", "cpu", "--calibration"])
        .arg(cal)
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// The drill.json a run wrote into `out`.
fn drill_json(out: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(out.join("drill.json")).unwrap()).unwrap()
}

#[test]
fn drill_ahead_writes_the_tradeoff_of_each_spacing_against_none() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drill");
    let cal = calibration(dir.path());
    let extra = [
        "--holes",
        "3",
        "--max-sections",
        "8",
        "--duration",
        "0.6",
        "--spacings",
        "3,6",
    ];
    assert_ok(&drill_ahead(&cal, &out, &extra));
    let v = drill_json(&out);
    let groups = v["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 3, "3 m, 6 m and none");
    assert!(groups[2]["spacing_m"].is_null());
    let rows = v["tradeoff"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, group) in rows.iter().zip(groups) {
        // The trade-off's depth is the group's, and its gain is paired against none's holes.
        assert_eq!(row["depth_m"], group["depth_m"]);
        let holes = v["holes"].as_array().unwrap();
        let k = rows.iter().position(|r| r == row).unwrap();
        let gains: Vec<f64> = holes[k]["holes"]
            .as_array()
            .unwrap()
            .iter()
            .zip(holes[2]["holes"].as_array().unwrap())
            .map(|(a, b)| a["depth_m"].as_f64().unwrap() - b["depth_m"].as_f64().unwrap())
            .collect();
        let mean = gains.iter().sum::<f64>() / gains.len() as f64;
        assert!((row["gain_m"]["mean"].as_f64().unwrap() - mean).abs() < 1e-9);
    }
    let md = std::fs::read_to_string(out.join("drill.md")).unwrap();
    assert!(md.contains("| 3 |") && md.contains("| 6 |"), "{md}");
    assert!(out.join("depth_per_stabilizer.svg").exists());
}

#[test]
fn drill_ahead_refuses_bad_input_by_name_and_leaves_no_stale_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("drill");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("drill.json"), "{}").unwrap();
    let cal = calibration(dir.path());
    let run = |extra: &[&str], cal: &Path| drill_ahead(cal, &out, extra);
    let o = run(&["--spacings", "4,-2"], &cal);
    assert!(!o.status.success());
    assert!(
        failure_text(&o).contains("--spacings: -2"),
        "{}",
        failure_text(&o)
    );
    let o = run(&[], &dir.path().join("missing.json"));
    assert!(!o.status.success());
    assert!(
        failure_text(&o).contains("--calibration"),
        "{}",
        failure_text(&o)
    );
    std::fs::write(&cal, "{\"specific_energy_ratio\": 1}").unwrap();
    let o = run(&[], &cal);
    assert!(
        failure_text(&o).contains("not a calibration"),
        "{}",
        failure_text(&o)
    );
    let o = run(&["--holes", "0"], &calibration(dir.path()));
    assert!(!o.status.success());
    let text = failure_text(&o);
    assert!(
        text.contains("holes") && text.lines().count() <= 2,
        "{text}"
    );
    assert!(
        !out.join("drill.json").exists(),
        "a stale drill.json survived a failed run"
    );
}

#[test]
fn drill_ahead_runs_the_calibrations_run_length_unless_told_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("calibration.json");
    let mut c: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(calibration(dir.path())).unwrap()).unwrap();
    c["field_duration_s"] = serde_json::json!(0.6);
    std::fs::write(&cal, c.to_string()).unwrap();
    let out = dir.path().join("drill");
    let run = |extra: &[&str]| {
        let mut args = vec!["--holes", "2", "--max-sections", "3", "--spacings", "4"];
        args.extend_from_slice(extra);
        let o = drill_ahead(&cal, &out, &args);
        assert_ok(&o);
        (
            drill_json(&out),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (v, err) = run(&[]);
    assert_eq!(v["model"]["duration_s"], 0.6);
    assert!(!err.contains("note:"), "{err}");
    let (v, err) = run(&["--duration", "0.4", "--set", "stabilizer_oversize_m=0.03"]);
    assert_eq!(v["model"]["duration_s"], 0.4);
    assert_eq!(v["rod"]["stabilizer_oversize_m"], 0.03);
    assert!(err.contains("note: --duration 0.4 s"), "{err}");
}

#[test]
fn the_bracket_refuses_choices_it_sets_itself() {
    let dir = tempfile::tempdir().unwrap();
    let cal = calibration(dir.path());
    for extra in [
        &["--bracket", "--tilt-weight", "0"][..],
        &["--bracket", "--set", "wall_friction=0.3"][..],
        &["--bracket", "--first-stabilizer-m", "0.77"][..],
    ] {
        let o = drill_ahead(&cal, &dir.path().join("b"), extra);
        let err = failure_text(&o);
        assert!(err.contains("invalid --bracket"), "{extra:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}
