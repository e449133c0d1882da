//! `[stopping]`: rounds add rods until each grid point's precision meets the targets; a stop at
//! N rods gives the one-round run of N bit for bit; the cap; bad input.

mod common;

use common::{assert_ok, auger, failure_text};
use std::path::Path;

/// Two hardness levels of short rods, until the mean radius anywhere is known to 3 % and the
/// exceedance to ±0.15.
fn stopping() -> String {
    format!(
        "[sweep]\ninstances = 8\nseed = 5\n{}{STOPPING_TAIL}",
        common::SHORT_RODS
    )
}

const STOPPING_TAIL: &str = r#"
[random.wall_friction]
dist = "uniform"
low = 0.2
high = 0.4
[grid]
hardness_f = [4.65, 2.7]
[spacing_study]
radius_limit_mm = 14.0
target_probability = 0.5
[stopping]
mean_relative_se = 0.03
probability_ci_half_width = 0.15
max_instances = 128
"#;

fn sweep(dir: &Path, name: &str, text: &str) -> (std::process::Output, std::path::PathBuf) {
    common::sweep_text(dir, name, text, &["--csv"])
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn a_stop_at_n_is_the_one_round_run_of_n_bit_for_bit_and_meets_its_targets() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("doubling", stopping()),
        (
            "batches",
            stopping().replace("max_instances = 128", "max_instances = 128\nbatch = 12"),
        ),
    ] {
        let (o, out) = sweep(dir.path(), name, &text);
        assert_ok(&o);
        let report = json(&out.join("stopping.json"));
        assert_eq!(report["stopped_by"], "targets", "{report}");
        let rounds = report["rounds"].as_array().unwrap();
        assert!(rounds.len() > 1, "the first round is not enough: {report}");
        let last = rounds.last().unwrap();
        assert!(last["worst_mean_relative_se"].as_f64().unwrap() <= 0.03);
        assert!(last["worst_probability_ci_half_width"].as_f64().unwrap() <= 0.15);
        for r in &rounds[..rounds.len() - 1] {
            assert_eq!(
                r["targets_met"], false,
                "it went on only while a target was unmet"
            );
        }
        assert!(
            !out.join("round.json").exists(),
            "the partial round is gone at the end"
        );
        let n = last["instances_per_group"].as_u64().unwrap();
        // The same file with instances = N: one round, the same records.
        let one = text.replace("instances = 8\n", &format!("instances = {n}\n"));
        let (o, single) = sweep(dir.path(), &format!("{name}-single"), &one);
        assert_ok(&o);
        assert_eq!(
            json(&single.join("stopping.json"))["rounds"]
                .as_array()
                .unwrap()
                .len(),
            1
        );
        for file in ["results.json", "instances.csv", "instances.parquet"] {
            assert_eq!(
                std::fs::read(out.join(file)).unwrap(),
                std::fs::read(single.join(file)).unwrap(),
                "{name}: {file} of the stop at {n} vs one round of {n}"
            );
        }
        println!(
            "{name}: stopped at {n} rods per grid point after {} rounds",
            rounds.len()
        );
    }
}

#[test]
fn an_unreachable_target_stops_at_the_cap_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let text = stopping()
        .replace("mean_relative_se = 0.03", "mean_relative_se = 1e-6")
        .replace("max_instances = 128", "max_instances = 32");
    let (o, out) = sweep(dir.path(), "cap", &text);
    assert_ok(&o);
    let report = json(&out.join("stopping.json"));
    assert_eq!(report["stopped_by"], "cap");
    let rounds = report["rounds"].as_array().unwrap();
    assert_eq!(rounds.last().unwrap()["instances_per_group"], 32);
    assert!(String::from_utf8_lossy(&o.stdout).contains("stopped by cap"));
}

#[test]
fn bad_stopping_input_is_one_line_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for (from, to, field) in [
        (
            "mean_relative_se = 0.03",
            "mean_relative_se = 0.0",
            "stopping.mean_relative_se",
        ),
        (
            "probability_ci_half_width = 0.15",
            "probability_ci_half_width = 0.7",
            "stopping.probability_ci_half_width",
        ),
        (
            "max_instances = 128",
            "max_instances = 4",
            "stopping.max_instances",
        ),
        // At the cap it would not fit in memory: refused before anything runs.
        (
            "max_instances = 128",
            "max_instances = 2000000000",
            "stopping.max_instances",
        ),
        // More than 2^32 instances over the grid points.
        (
            "max_instances = 128",
            "max_instances = 4000000000",
            "stopping.max_instances",
        ),
        (
            "max_instances = 128",
            "max_instances = 128\nbatch = 0",
            "stopping.batch",
        ),
        (
            "seed = 5",
            "seed = 5\ndesign = \"latin-hypercube\"",
            "sweep.design",
        ),
        (
            "mean_relative_se = 0.03\nprobability_ci_half_width = 0.15\n",
            "",
            "stopping",
        ),
        (
            "max_instances = 128",
            "max_instances = 128\noutputs = [\"radius\"]",
            "stopping.outputs",
        ),
    ] {
        let (o, out) = sweep(dir.path(), "bad", &stopping().replace(from, to));
        let err = failure_text(&o);
        assert_eq!(err.trim().lines().count(), 1, "{to}: {err}");
        assert!(err.contains(field), "{to}: {err}");
        assert!(!out.join("results.json").exists());
    }
    let file = dir.path().join("s.toml");
    std::fs::write(&file, stopping()).unwrap();
    let o = auger()
        .arg("sweep")
        .arg(&file)
        .args(["--shard", "0/2", "--out"])
        .arg(dir.path().join("shard"))
        .output()
        .unwrap();
    let err = failure_text(&o);
    assert!(err.contains("invalid --shard = 0/2"), "{err}");
}

/// With `[sensitivity]`, rounds double N until every S1 and ST interval is narrow enough; the
/// stop at N is the one-round design of N, indices and all.
#[test]
fn a_sensitivity_sweep_stops_on_its_index_intervals_and_matches_the_one_round_design() {
    let dir = tempfile::tempdir().unwrap();
    let text = common::SMALL_SENSITIVITY_SWEEP.replace(
        "outputs = [\"max_radius_any_mm\", \"p2_max_radius_mm\", \"exceedance\"]",
        "outputs = [\"p1_mean_radius_mm\"]",
    ) + "[stopping]\nindex_ci_half_width = 0.45\nmax_base_samples = 64\n";
    let (o, out) = sweep(dir.path(), "sens", &text);
    assert_ok(&o);
    let report = json(&out.join("stopping.json"));
    assert_eq!(report["stopped_by"], "targets", "{report}");
    let rounds = report["rounds"].as_array().unwrap();
    let last = rounds.last().unwrap();
    assert!(rounds.len() >= 2, "{report}");
    assert!(last["worst_index_ci_half_width"].as_f64().unwrap() <= 0.45);
    let n = last["base_samples"].as_u64().unwrap();
    let one = text.replace("base_samples = 16", &format!("base_samples = {n}"));
    let (o, single) = sweep(dir.path(), "sens-single", &one);
    assert_ok(&o);
    for file in [
        "sensitivity.json",
        "results.json",
        "instances.csv",
        "instances.parquet",
    ] {
        assert_eq!(
            std::fs::read(out.join(file)).unwrap(),
            std::fs::read(single.join(file)).unwrap(),
            "{file}: the stop at N = {n} vs the one-round design"
        );
    }
    // A sensitivity sweep stops on its indices alone.
    let (o, _) = sweep(
        dir.path(),
        "sens-bad",
        &text.replace("index_ci_half_width = 0.45", "mean_relative_se = 0.1"),
    );
    let err = failure_text(&o);
    assert!(err.contains("index_ci_half_width alone"), "{err}");
}
