//! Every command under the rules `sweep` keeps: input validated before anything is computed,
//! divergence reported and refused, no number without its meaning (censoring, missing
//! intervals, coarse steps), sections a command does not run refused, errors that point at
//! the field, line and value. Each case ends in a one-line refusal or a clearly marked result,
//! and none may hang: every command runs under a time bound that fails the test instead.

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use common::{assert_ok, auger, failure_text, optimize_small, SHORT_RODS};

/// Runs `cmd`, failing the test if it has not exited within `limit` (a hang is a failure,
/// not a stuck suite).
fn bounded(mut cmd: Command, limit: Duration) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = vec![];
            pipe.read_to_end(&mut bytes).ok();
            bytes
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > limit {
            child.kill().ok();
            child.wait().ok();
            panic!("{cmd:?} did not exit within {limit:?}: it hangs");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Output {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
    }
}

const LIMIT: Duration = Duration::from_secs(120);

/// A calibration file with `field` replaced by `value` (JSON text), without a fingerprint.
fn calibration(dir: &Path, name: &str, field: &str, value: &str) -> PathBuf {
    let mut c = common::quick_calibration();
    c["field_duration_s"] = 0.6.into();
    if !field.is_empty() {
        c[field] = serde_json::from_str(value).unwrap();
    }
    let path = dir.join(format!("{name}.json"));
    std::fs::write(&path, c.to_string()).unwrap();
    path
}

fn drill_ahead(cal: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut c = auger();
    c.args(["drill-ahead", "--backend", "cpu", "--calibration"])
        .arg(cal)
        .arg("--out")
        .arg(out)
        .args(extra);
    bounded(c, LIMIT)
}

/// A one-line refusal naming `field`, with no result file `result` in `out`.
fn refused(o: &Output, field: &str, out: &Path, result: &str) -> String {
    let err = failure_text(o);
    let err = err.trim();
    assert_eq!(err.lines().count(), 1, "one line naming {field}: {err}");
    assert!(err.contains(field), "names {field}: {err}");
    assert!(!out.join(result).exists(), "{result} written after: {err}");
    err.to_string()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Before: a calibration with a cutting-law scale of 0 or 10⁶, or a step of 0.01 s, hung in
/// the plot's tick search. Now each is refused before anything runs.
#[test]
fn drill_ahead_refuses_impossible_calibrations_and_steps_instead_of_hanging() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    for (field, value, named) in [
        (
            "specific_energy_ratio",
            "0",
            "calibration.specific_energy_ratio",
        ),
        (
            "specific_energy_ratio",
            "1e6",
            "calibration.specific_energy_ratio",
        ),
        ("field_steerability", "-1", "calibration.field_steerability"),
        (
            "field_cylinder_area_m2",
            "0",
            "calibration.field_cylinder_area_m2",
        ),
        ("field_steerability", "\"x\"", "field_steerability"),
    ] {
        let cal = calibration(dir.path(), "bad", field, value);
        refused(&drill_ahead(&cal, &out, &[]), named, &out, "drill.json");
    }
    let cal = calibration(dir.path(), "good", "", "");
    let e = refused(
        &drill_ahead(&cal, &out, &["--set", "dt_s=0.01"]),
        "dt_s = 0.01",
        &out,
        "drill.json",
    );
    assert!(e.contains("step"), "{e}");
    // A key the study sets itself would be silently overridden.
    for kv in ["stabilizer_spacing_m=2", "hardness_f=3", "length_m=10"] {
        let key = kv.split('=').next().unwrap();
        let e = refused(
            &drill_ahead(&cal, &out, &["--set", kv]),
            key,
            &out,
            "drill.json",
        );
        assert!(e.contains("drill-ahead sets"), "{e}");
    }
}

/// A calibration sealed by `auger calibrate` and edited afterwards is told apart.
#[test]
fn drill_ahead_verifies_a_calibrations_fingerprint() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let sealed = auger::reproduce::calibration_file::seal(
        auger::reproduce::calibration_file::parse(
            &std::fs::read_to_string(calibration(dir.path(), "c", "", "")).unwrap(),
            "c",
        )
        .unwrap(),
    );
    let mut v = serde_json::to_value(&sealed).unwrap();
    v["field_steerability"] = serde_json::json!(0.05);
    let cal = dir.path().join("edited.json");
    std::fs::write(&cal, v.to_string()).unwrap();
    refused(
        &drill_ahead(&cal, &out, &[]),
        "calibration.fingerprint",
        &out,
        "drill.json",
    );
}

/// Holes stopped by --max-sections are shown as censored (≥) on the console and in drill.md,
/// with the conclusion saying it rests on them; one hole per layout gives no interval.
#[test]
fn drill_ahead_marks_censored_holes_and_missing_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let cal = calibration(dir.path(), "c", "", "");
    let o = drill_ahead(
        &cal,
        &out,
        &["--holes", "1", "--max-sections", "3", "--spacings", "4"],
    );
    assert_ok(&o);
    let md = std::fs::read_to_string(out.join("drill.md")).unwrap();
    for text in [&stdout(&o), &md] {
        assert!(
            text.contains("≥ 4.5"),
            "censored depth shown as a bound: {text}"
        );
        assert!(text.contains("censored"), "{text}");
        assert!(text.contains("n/a"), "no zero-width interval: {text}");
        assert!(
            !text.contains("No spacing gains"),
            "no conclusion from one hole: {text}"
        );
    }
    assert!(
        stderr(&o).contains("warning: 2 holes were still in the seam"),
        "{}",
        stderr(&o)
    );
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("drill.json")).unwrap()).unwrap();
    assert!(
        v["tradeoff"][0]["gain_m"]["ci95"][0].is_null(),
        "{}",
        v["tradeoff"][0]
    );
    assert_eq!(v["tradeoff"][0]["censored"], 1);
    assert!(v["warnings"].as_array().unwrap().len() >= 2);
}

/// Memory is estimated before anything is allocated, and a study too large is refused by the
/// flag that sizes it.
#[test]
fn oversized_studies_are_refused_before_they_allocate() {
    let have = auger::sweep::estimate::available_memory().unwrap_or(u64::MAX);
    if have > 400_000_000_000 {
        eprintln!("skipping: this machine has {have} bytes available, more than the cases need");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let cal = calibration(dir.path(), "c", "", "");
    refused(
        &drill_ahead(&cal, &out, &["--holes", "4000000"]),
        "--holes = 4000000",
        &out,
        "drill.json",
    );
    let text = optimize_small()
        .replace("round = 8", "round = 100000000")
        .replace("max_rods = 32", "max_rods = 100000000");
    let (o, out) = common::command_on_text("optimize-spacing", dir.path(), "big", &text, &[]);
    refused(&o, "optimize.round = 100000000", &out, "spacing.json");
}

/// Diverged rods are reported and refused by optimize-spacing as by sweep, never counted as
/// exceedances; its rods' plausible-range warnings are printed.
#[test]
fn optimize_spacing_refuses_diverged_rods_and_warns_on_implausible_ones() {
    let dir = tempfile::tempdir().unwrap();
    let text = optimize_small().replace("[overrides]\n", "[overrides]\nwall_friction = 1e9\n");
    let (o, out) = common::command_on_text("optimize-spacing", dir.path(), "div", &text, &[]);
    let err = failure_text(&o);
    assert!(
        err.contains("warning: wall_friction = 1000000000 is outside the plausible range"),
        "{err}"
    );
    let last = err.trim().lines().last().unwrap();
    assert!(
        last.contains("diverged") && last.contains("allow_diverged"),
        "{err}"
    );
    assert!(!out.join("spacing.json").exists());
}

/// A section a command does not run is refused, naming the command that runs it.
#[test]
fn sections_a_command_does_not_run_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (o, out) = common::sweep_text(dir.path(), "opt", &optimize_small(), &[]);
    let e = refused(&o, "invalid optimize = ", &out, "results.json");
    assert!(e.contains("auger optimize-spacing"), "{e}");
    let no_study = optimize_small().replace(
        "[spacing_study]\nradius_limit_mm = 14.0\ntarget_probability = 0.3\n",
        "",
    );
    let (o, out) = common::command_on_text("optimize-spacing", dir.path(), "ns", &no_study, &[]);
    refused(&o, "spacing_study", &out, "spacing.json");
}

/// Ctrl-C during reproduce or calibrate leaves no earlier result looking like this run's: the
/// folder (file) is claimed, and emptied of earlier outputs, before anything is computed.
#[test]
fn reproduce_and_calibrate_own_their_outputs_from_the_start() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("r");
    std::fs::create_dir_all(&folder).unwrap();
    for stale in ["report.json", "report.md", "radius_depth_f4.65.svg"] {
        std::fs::write(folder.join(stale), "stale").unwrap();
    }
    let file = dir.path().join("calibration.json");
    std::fs::write(&file, "stale").unwrap();
    for (args, check) in [
        (
            vec!["reproduce", "--quick", "--backend", "cpu", "--out"],
            folder.join("report.json"),
        ),
        (
            vec!["calibrate", "--quick", "--backend", "cpu", "--out"],
            file.clone(),
        ),
    ] {
        let target = if args[0] == "reproduce" {
            &folder
        } else {
            &file
        };
        let mut child = auger()
            .args(&args)
            .arg(target)
            .stderr(Stdio::null())
            .stdout(Stdio::null())
            .spawn()
            .unwrap();
        // Claimed at once: wait until the stale marker is gone, then interrupt.
        let start = Instant::now();
        while std::fs::read_to_string(&check).is_ok_and(|t| t == "stale") {
            assert!(start.elapsed() < LIMIT, "{args:?} never claimed its output");
            std::thread::sleep(Duration::from_millis(10));
        }
        unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
        child.wait().unwrap();
        let left = std::fs::read_to_string(&check).unwrap_or_default();
        assert_ne!(left, "stale", "{args:?}: the earlier result survived");
    }
    for stale in ["report.md", "radius_depth_f4.65.svg"] {
        assert!(
            !folder.join(stale).exists()
                || std::fs::read_to_string(folder.join(stale)).unwrap() != "stale"
        );
    }
    // A bad --out is found before computing: a folder under a plain file.
    let blocked = dir.path().join("plain");
    std::fs::write(&blocked, "").unwrap();
    for (cmd, out) in [
        ("reproduce", blocked.join("sub")),
        ("calibrate", blocked.join("sub/c.json")),
    ] {
        let mut c = auger();
        c.args([cmd, "--quick", "--backend", "cpu", "--out"])
            .arg(&out);
        let o = bounded(c, Duration::from_secs(20));
        let err = failure_text(&o);
        assert_eq!(err.trim().lines().count(), 1, "{cmd}: {err}");
        assert!(err.contains("plain"), "{cmd}: {err}");
    }
}

/// Errors that point: a TOML type error names the key path and its line, a syntax error its
/// line and column, an impossible draw its distribution's field and the value drawn, and a
/// truncated normal holding almost none of its mass is refused.
#[test]
fn sweep_file_errors_name_the_key_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        ("[sweep]\ninstances = \"two\"\n", "sweep.instances: line 2, column 13"),
        ("[sweep]\ninstances = 2\n[overrides\n", "line 3, column"),
        (
            "[sweep]\ninstances = 2\n[random.clearance_m]\ndist = \"truncated-normal\"\nmean = 0.05\nstd = 0.001\nlow = 0.4\nhigh = 0.45\n",
            "invalid random.clearance_m.low = 0.4",
        ),
        (
            "[sweep]\ninstances = 16\n[random.clearance_m]\ndist = \"normal\"\nmean = 0.01\nstd = 0.05\n",
            "invalid random.clearance_m = -",
        ),
    ];
    for (k, (text, expected)) in cases.into_iter().enumerate() {
        let (o, out) = common::sweep_text(dir.path(), &format!("bad{k}"), text, &[]);
        let e = refused(&o, expected, &out, "results.json");
        if expected.contains("= -") {
            assert!(
                e.contains("drawn for instance") && e.contains("normal(mean 0.01, std 0.05)"),
                "{e}"
            );
        }
    }
}

/// `auger simulate` of a 0.4 s rod (0.1 s settling) on the CPU into `out`, with `extra` flags.
fn short_simulate(extra: &[&str], out: &Path) -> Output {
    let mut c = auger();
    c.args(["simulate", "--backend", "cpu", "--duration", "0.4"])
        .args(["--set", "settle_s=0.1"])
        .args(extra)
        .arg("--out")
        .arg(out);
    bounded(c, LIMIT)
}

/// Implausible values a user sets are warned about; a coarse step run anyway is marked in
/// the outputs.
#[test]
fn implausible_settings_warn_and_coarse_steps_are_marked() {
    let dir = tempfile::tempdir().unwrap();
    for (set, field) in [
        ("density_kg_m3=1e-9", "density_kg_m3"),
        ("spin_up_s=0.3", "spin_up_s"),
    ] {
        let o = short_simulate(&["--set", set], &dir.path().join(field));
        assert!(
            stderr(&o).contains(&format!("warning: {field} = ")),
            "{set}: {}",
            stderr(&o)
        );
    }
    let out = dir.path().join("coarse");
    assert_ok(&short_simulate(
        &["--dt", "0.001", "--allow-coarse-dt"],
        &out,
    ));
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["coarse_dt"]["dt_s"], 0.001, "{}", v["coarse_dt"]);
    let text = format!(
        "[sweep]\ninstances = 2\nallow_coarse_dt = true\n{}",
        SHORT_RODS.replace("[overrides]\n", "[overrides]\ndt_s = 0.001\n")
    );
    let (o, out) = common::sweep_text(dir.path(), "coarse_sweep", &text, &[]);
    assert_ok(&o);
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(v["coarse_dt"]["allowed"], true, "{v}");
    assert_eq!(v["coarse_dt"]["groups_above_step_limit"][0], 0, "{v}");
}

/// bench checks its sizes before it measures the machine.
#[test]
fn bench_refuses_a_bad_rod_before_measuring() {
    let mut c = auger();
    c.args(["bench", "--cells", "2", "--backends", "cpu"]);
    let o = bounded(c, Duration::from_secs(20));
    let err = failure_text(&o);
    assert_eq!(
        err.trim(),
        "error: invalid --cells = 2: must lie in 4..=128"
    );
}
