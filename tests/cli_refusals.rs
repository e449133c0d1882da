//! Results right or refused: a diverged sweep writes no results unless allowed (then it counts
//! them as exceeding), a diverged rod is refused in one line, and a step above the limit is
//! refused naming the instance.

mod common;

use common::{assert_ok, auger, failure_text, json, run_sweep, DIVERGING};

#[test]
fn a_diverged_sweep_fails_unless_allowed_and_then_counts_them_as_exceeding() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("a");
    let o = run_sweep(DIVERGING, &out);
    let err = failure_text(&o);
    assert!(err.contains("3 of 6 instances diverged"), "{err}");
    assert!(
        !out.join("results.json").exists(),
        "no results for a diverged sweep"
    );
    let csv = std::fs::read_to_string(out.join("instances.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "diverged_at_s").unwrap();
    let marked = csv
        .lines()
        .skip(1)
        .filter(|l| !l.split(',').nth(col).unwrap().is_empty())
        .count();
    assert_eq!(marked, 3);

    let allowed = DIVERGING.replace("seed = 4", "seed = 4\nallow_diverged = true");
    let out = dir.path().join("b");
    let o = run_sweep(&allowed, &out);
    assert_ok(&o);
    let v = json(&out.join("results.json"));
    assert_eq!(v["groups"][0]["diverged"], 0);
    assert_eq!(v["groups"][1]["diverged"], 3);
    // The diverged group's statistics are of no rod, never zeros passed off as quiet rods.
    assert!(v["groups"][1]["max_radius_mm"]["mean"][0].is_null());
    // With a 200 mm limit no healthy rod exceeds; the diverged ones all count as exceeding.
    let study = &v["spacing_study"];
    let probs: Vec<f64> = study
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["exceedance_probability"][0].as_f64().unwrap())
        .collect();
    assert_eq!(probs, [0.0, 1.0]);
}

#[test]
fn simulate_refuses_a_diverged_rod_in_one_line_and_writes_no_summary() {
    let dir = tempfile::tempdir().unwrap();
    let o = auger()
        .args([
            "simulate",
            "--backend",
            "cpu",
            "--duration",
            "1.5",
            "--allow-coarse-dt",
        ])
        .args(["--set", "wall_stiffness_per_hardness_n_per_m=1e10", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let err = failure_text(&o);
    let last = err.trim().lines().last().unwrap();
    assert!(
        last.starts_with("error: the rod's state diverged at t = "),
        "{err}"
    );
    assert!(
        last.contains("wall_stiffness_per_hardness_n_per_m"),
        "{err}"
    );
    assert!(!dir.path().join("summary.json").exists());
}

#[test]
fn a_step_above_the_limit_is_refused_with_the_instance_named() {
    let dir = tempfile::tempdir().unwrap();
    let coarse = "[sweep]\ninstances = 2\n[overrides]\nduration_s = 1.5\ndt_s = 0.005\n";
    let o = run_sweep(coarse, &dir.path().join("c"));
    let err = failure_text(&o);
    assert!(
        err.contains("invalid instance = 0")
            && err.contains("dt_s = 0.005: above the largest step"),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
