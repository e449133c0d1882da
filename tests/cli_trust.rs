//! Numbers right or refused (issue 10): diverged instances, the step limit, the spacing study's
//! groups, tampered shards and output folders that belong to one run.

mod common;

use common::{assert_ok, auger, failure_text};
use std::path::Path;

/// A sweep whose second wall-stiffness level makes every rod diverge within its first steps.
const DIVERGING: &str = r#"
[sweep]
instances = 3
seed = 4
allow_coarse_dt = true
[overrides]
duration_s = 1.2
settle_s = 0.2
[grid]
wall_stiffness_per_hardness_n_per_m = [4.0e6, 1.0e10]
[spacing_study]
radius_limit_mm = 200.0
target_probability = 0.5
"#;

fn run_sweep(text: &str, out: &Path) -> std::process::Output {
    let file = out.with_extension("toml");
    std::fs::write(&file, text).unwrap();
    auger()
        .args([
            "sweep",
            file.to_str().unwrap(),
            "--backend",
            "cpu",
            "--csv",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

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
fn merge_refuses_a_tampered_or_corrupt_shard_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.toml");
    std::fs::copy("sweeps/smoke.toml", &file).unwrap();
    for i in 0..2 {
        let o = auger()
            .args(["sweep", file.to_str().unwrap(), "--backend", "cpu"])
            .args(["--shard", &format!("{i}/2"), "--out"])
            .arg(dir.path().join(format!("shard-{i}")))
            .output()
            .unwrap();
        assert_ok(&o);
    }
    let part = dir.path().join("shard-1/instances.parquet");
    let manifest = dir.path().join("shard-1/manifest.json");
    let (good_part, good_manifest) = (
        std::fs::read(&part).unwrap(),
        std::fs::read_to_string(&manifest).unwrap(),
    );
    let restore = || {
        std::fs::write(&part, &good_part).unwrap();
        std::fs::write(&manifest, &good_manifest).unwrap();
    };
    let merge = |tag: &str| {
        auger()
            .args(["merge"])
            .arg(dir.path().join("shard-0"))
            .arg(dir.path().join("shard-1"))
            .arg("--out")
            .arg(dir.path().join(format!("merged-{tag}")))
            .output()
            .unwrap()
    };
    let refused = |tag: &str, expected: &str| {
        let o = merge(tag);
        let err = failure_text(&o);
        assert!(err.contains(expected), "{tag}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{tag}: one line: {err}");
        assert!(!dir
            .path()
            .join(format!("merged-{tag}/results.json"))
            .exists());
        restore();
    };
    // One byte of the part changed.
    let mut edited = good_part.clone();
    let middle = edited.len() / 2;
    edited[middle] ^= 0x40;
    std::fs::write(&part, &edited).unwrap();
    refused(
        "edited",
        "shard-1/instances.parquet: refused: its content changed",
    );
    // The part truncated, as by a full disk.
    std::fs::write(&part, &good_part[..good_part.len() - 100]).unwrap();
    refused("truncated", "shard-1/instances.parquet: refused:");
    // The manifest cut short.
    std::fs::write(&manifest, &good_manifest[..good_manifest.len() / 2]).unwrap();
    refused("manifest", "shard-1/manifest.json: refused: not a manifest");
    // An out-of-range shard index.
    let mut m: serde_json::Value = serde_json::from_str(&good_manifest).unwrap();
    m["shard"]["index"] = serde_json::json!(7);
    std::fs::write(&manifest, m.to_string()).unwrap();
    refused("index", "shard = 7/2");
    // Shard 0's part passed off as shard 1's, its manifest's size and checksum made to match:
    // the rows' indices give it away.
    let other = dir.path().join("shard-0/instances.parquet");
    std::fs::copy(&other, &part).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&good_manifest).unwrap();
    m["part_bytes"] = serde_json::json!(std::fs::metadata(&part).unwrap().len());
    m["part_sha256"] =
        serde_json::json!(auger::sweep::table::manifest::sha256_file(&part).unwrap());
    std::fs::write(&manifest, m.to_string()).unwrap();
    refused("swapped", "shard-1/instances.parquet: refused:");
    assert_ok(&merge("good"));
    // Into a shard's own folder: refused before anything of it is removed.
    let o = auger()
        .args(["merge"])
        .arg(dir.path().join("shard-0"))
        .arg(dir.path().join("shard-1"))
        .arg("--out")
        .arg(dir.path().join("shard-1"))
        .output()
        .unwrap();
    let err = failure_text(&o);
    assert!(
        err.contains("invalid --out") && err.contains("being merged"),
        "{err}"
    );
    assert_eq!(std::fs::read(&part).unwrap(), good_part);
}

#[test]
fn a_failed_run_leaves_no_earlier_result_behind() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let o = run_sweep(&std::fs::read_to_string("sweeps/smoke.toml").unwrap(), &out);
    assert_ok(&o);
    assert!(out.join("results.json").exists());
    assert!(out.join("radius_depth_group3.svg").exists());
    // The same folder, a run that fails after claiming it (every rod diverges).
    let o = run_sweep(DIVERGING, &out);
    assert!(!o.status.success());
    assert!(
        !out.join("results.json").exists(),
        "the earlier results.json is gone"
    );
    assert!(!out.join("radius_depth_group3.svg").exists());
}

#[test]
fn sigterm_stops_a_sweep_leaving_nothing_that_looks_complete() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let file = dir.path().join("long.toml");
    std::fs::write(
        &file,
        "[sweep]\ninstances = 400\n[overrides]\nduration_s = 6.0\n",
    )
    .unwrap();
    let mut child = auger()
        .args(["sweep", file.to_str().unwrap(), "--backend", "cpu", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let _ = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(128 + 15));
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        // The checkpoint is what --resume continues from; nothing in it reads as a result.
        .filter(|n| n != ".auger.lock" && n != "checkpoint")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn a_sweep_whose_table_cannot_fit_on_disk_is_refused_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let o = auger()
        .args([
            "sweep",
            "sweeps/smoke.toml",
            "--backend",
            "cpu",
            // 4·10⁹ rods: terabytes of table, on any disk a test runs on.
            "--instances",
            "1000000000",
        ])
        .arg("--out")
        .arg(dir.path().join("m"))
        .output()
        .unwrap();
    let err = failure_text(&o);
    assert!(
        err.contains("invalid sweep.instances") && err.contains("GB of disk in the output folder"),
        "{err}"
    );
    assert!(!err.contains("panicked"));
}

#[test]
fn negative_numbers_reach_the_fields_own_check() {
    let o = auger()
        .args(["simulate", "--backend", "cpu", "--hardness", "-1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        err.trim(),
        "error: invalid hardness_f = -1: must be a finite number > 0"
    );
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
fn the_main_command_prints_no_driver_errors_without_xdg_runtime_dir() {
    let dir = tempfile::tempdir().unwrap();
    let o = auger()
        .env_remove("XDG_RUNTIME_DIR")
        // A fresh temporary folder, so the runtime folder auger makes is this test's own.
        .env("TMPDIR", dir.path())
        .args(["sweep", "sweeps/smoke.toml", "--instances", "4", "--out"])
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert_ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    for line in err.lines() {
        assert!(
            !line.starts_with("error") && !line.contains("XDG_RUNTIME_DIR"),
            "stderr of a successful run has a line that reads as a failure: {line}"
        );
    }
}

#[test]
fn help_describes_every_positional_argument_and_shows_defaults() {
    for cmd in ["sweep", "merge", "slurm"] {
        let o = auger().args([cmd, "--help"]).output().unwrap();
        assert_ok(&o);
        let help = String::from_utf8_lossy(&o.stdout);
        let args: Vec<&str> = help
            .lines()
            .skip_while(|l| !l.starts_with("Arguments:"))
            .skip(1)
            .take_while(|l| !l.trim().is_empty())
            .collect();
        assert!(!args.is_empty(), "{cmd}: no Arguments section:\n{help}");
        for line in args {
            let described = line.trim().split_once("  ").map(|(_, d)| d.trim());
            assert!(
                described.is_some_and(|d| !d.is_empty()),
                "{cmd}: positional without a description: {line:?}"
            );
        }
    }
    let o = auger().args(["sweep", "--help"]).output().unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(help.contains("[default: out/sweep]"), "{help}");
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
