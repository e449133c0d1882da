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

/// `auger bench --tune`: every workgroup size times every dispatch plan measured, the fastest
/// named best and used for the GPU rows, and the file read back by `AUGER_GPU_TUNING`.
#[test]
fn bench_tunes_the_gpu_and_the_engine_reads_the_tuning() {
    let require_gpu = std::env::var("AUGER_REQUIRE_GPU").as_deref() == Ok("1");
    let small = [
        "--instances",
        "96",
        "--cells",
        "10",
        "--steps",
        "12",
        "--json",
    ];
    let out = auger()
        .args(["bench", "--backends", "gpu", "--tune"])
        .args(small)
        .env_remove("AUGER_GPU_TUNING")
        .output()
        .unwrap();
    if !out.status.success() && !require_gpu {
        eprintln!(
            "skipping: no GPU adapter ({}); set AUGER_REQUIRE_GPU=1 to make this a failure",
            String::from_utf8_lossy(&out.stderr).trim()
        );
        return;
    }
    common::assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let tuning = &v["tuning"];
    let rows = tuning["rows"].as_array().unwrap();
    // 4 workgroup sizes (lavapipe allows 256) × adaptive and 3 fixed plans.
    assert_eq!(rows.len(), 16, "{tuning}");
    let fastest = rows
        .iter()
        .max_by(|a, b| {
            a["instance_steps_per_s"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["instance_steps_per_s"].as_f64().unwrap())
        })
        .unwrap();
    let best = &tuning["best"];
    assert_eq!(best["workgroup_size"], fastest["workgroup_size"]);
    assert_eq!(best["steps_per_dispatch"], fastest["steps_per_dispatch"]);
    let gpu_row = &v["rows"][0];
    assert_eq!(&gpu_row["gpu_tuning"], best, "the rows run at the best");

    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("gpu-bench.json");
    std::fs::write(&file, &out.stdout).unwrap();
    let again = auger()
        .args(["bench", "--backends", "gpu"])
        .args(small)
        .env("AUGER_GPU_TUNING", &file)
        .output()
        .unwrap();
    common::assert_ok(&again);
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    assert_eq!(&w["rows"][0]["gpu_tuning"], best);
    assert!(w["tuning"].is_null());
    // `auger info` says which launch configuration the GPU backend will use, and from where.
    let info = auger()
        .args(["info", "--json"])
        .env("AUGER_GPU_TUNING", &file)
        .output()
        .unwrap();
    common::assert_ok(&info);
    let i: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    assert_eq!(&i["gpu_tuning"], best);
    assert!(i["gpu_tuning_source"]
        .as_str()
        .unwrap()
        .contains("AUGER_GPU_TUNING"));

    // A tuning file that is not one stops the run in one line that names the variable.
    let bad = dir.path().join("bad.json");
    std::fs::write(
        &bad,
        r#"{"workgroup_size": 48, "steps_per_dispatch": null}"#,
    )
    .unwrap();
    let refused = auger()
        .args(["simulate", "--backend", "gpu", "--duration", "2", "--out"])
        .arg(dir.path().join("sim"))
        .env("AUGER_GPU_TUNING", &bad)
        .output()
        .unwrap();
    let text = common::failure_text(&refused);
    assert!(
        text.contains("workgroup_size") && text.contains("48"),
        "{text}"
    );
    assert_eq!(text.trim().lines().count(), 1, "{text}");
    assert!(!dir.path().join("sim").join("summary.json").exists());
}

#[test]
fn tune_needs_the_gpu_backend() {
    let out = auger()
        .args(["bench", "--backends", "cpu", "--tune", "--instances", "16"])
        .output()
        .unwrap();
    let text = common::failure_text(&out);
    assert!(text.contains("invalid --tune"), "{text}");
}
