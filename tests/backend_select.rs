//! `--backend`: auto falls back to the CPU in one line, gpu fails clearly, on a machine without
//! adapters (simulated by asking wgpu for a backend this platform does not have).

mod common;

use std::process::Command;

/// `auger` as if the machine had no GPU: WGPU_BACKEND names a backend not built on Linux.
fn auger_without_adapters() -> Command {
    let mut c = common::auger();
    c.env("WGPU_BACKEND", "dx12");
    c
}

#[test]
fn auto_falls_back_to_the_cpu_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = auger_without_adapters()
        .args(["simulate", "--duration", "1.05", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let notes: Vec<&str> = stderr
        .lines()
        .filter(|l| l.contains("falling back to the CPU"))
        .collect();
    assert_eq!(notes.len(), 1, "stderr: {stderr}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("cpu backend"));
    assert!(dir.path().join("summary.json").exists());
}

#[test]
fn gpu_without_an_adapter_fails_with_a_clear_message_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("out");
    let out = auger_without_adapters()
        .args([
            "simulate",
            "--duration",
            "1.05",
            "--backend",
            "gpu",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("invalid --backend = gpu: no GPU adapter"),
        "stderr: {stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
    assert!(!out_dir.join("summary.json").exists());
}

#[test]
fn an_unknown_backend_is_refused() {
    let out = auger_without_adapters()
        .args(["sweep", "sweeps/smoke.toml", "--backend", "tpu"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("invalid --backend = tpu"),
        "stderr: {stderr}"
    );
}

#[test]
fn info_lists_no_adapters_and_says_auto_uses_the_cpu() {
    let out = auger_without_adapters().arg("info").output().unwrap();
    common::assert_ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("wgpu adapters (0)"), "{text}");
    assert!(text.contains("--backend auto uses: cpu"), "{text}");
}
