//! A run that fails, is stopped or cannot fit leaves nothing that looks complete: no earlier
//! result, no result of its own, and a sweep too large for the disk is refused before it starts.

mod common;

use common::{assert_ok, auger, failure_text, run_sweep, DIVERGING};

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
