//! `auger bench`: the JSON names, the ratio measured in the same run, and bad input.

mod common;

use common::auger;

#[test]
fn bench_json_has_rows_and_ratios() {
    let require_gpu = std::env::var("AUGER_REQUIRE_GPU").as_deref() == Ok("1");
    let out = auger()
        .args([
            "bench",
            "--instances",
            "64",
            "--cells",
            "20",
            "40",
            "--steps",
            "8",
            "--json",
        ])
        .output()
        .unwrap();
    common::assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["rows"].as_array().unwrap();
    let cpu: Vec<_> = rows.iter().filter(|r| r["backend"] == "cpu").collect();
    assert_eq!(cpu.len(), 2, "one cpu row per cell count");
    for r in rows {
        for key in ["backend", "device", "instances", "cells", "steps", "wall_s"] {
            assert!(!r[key].is_null(), "row lacks {key}: {r}");
        }
        assert_eq!(r["instances"], 64);
        assert_eq!(r["steps"], 8);
        let rate = r["instance_steps_per_s"].as_f64().unwrap();
        let wall = r["wall_s"].as_f64().unwrap();
        // The rate is the work over the wall time, not a separate estimate.
        assert!((rate * wall - 64.0 * 8.0).abs() < 1e-6 * 512.0);
        assert!(r["flops_per_instance_step"].as_u64().unwrap() > 1000);
    }
    // More cells, more work per step.
    assert!(
        cpu[1]["flops_per_instance_step"].as_u64() > cpu[0]["flops_per_instance_step"].as_u64()
    );
    let gpu_rows = rows.iter().filter(|r| r["backend"] == "gpu").count();
    let ratios = v["gpu_cpu_ratio"].as_array().unwrap();
    assert_eq!(ratios.len(), gpu_rows);
    if require_gpu {
        assert_eq!(gpu_rows, 2, "CI has lavapipe: gpu rows expected");
        for q in ratios {
            assert!(q["ratio"].as_f64().unwrap() > 0.0);
        }
    }
}

#[test]
fn bench_refuses_bad_sizes() {
    for (args, needle) in [
        (vec!["--instances", "0"], "invalid --instances = 0"),
        (vec!["--cells", "1000"], "invalid --cells = 1000"),
        (vec!["--steps", "1"], "invalid --steps = 1"),
        (vec!["--backends", "cpu,tpu"], "invalid --backend = tpu"),
    ] {
        let out = auger().arg("bench").args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
