//! Helpers shared by the verification tests.
#![allow(dead_code)]

use auger::low_level::cpu::Batch;
use auger::low_level::real::Real;
use auger::low_level::setup::Tables;
use auger::model::instance::InstanceParams;
use auger::observe::Observables;
use auger::Params;

/// Runs one instance of `p` for its full duration in precision R.
pub fn run_one<R: Real>(p: &Params, seed: u64) -> Observables {
    p.validate().expect("valid parameters");
    let tables = Tables::<R>::new(p);
    let mut batch = Batch::new(&tables, vec![InstanceParams::new(p, seed, 0)]);
    batch.run_with(p.steps(), |_| {});
    batch.observables().remove(0)
}

/// The paper preset, shortened for CI: 3 s with 1 s settling.
pub fn short_paper(duration: f64) -> Params {
    let mut p = Params::paper();
    p.duration_s = duration;
    p
}

/// The paper preset over `duration` s, observed after `settle` s.
pub fn short_rod(duration: f64, settle: f64) -> Params {
    let mut p = short_paper(duration);
    p.settle_s = settle;
    p
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// The GPU backend on whatever adapter wgpu finds (lavapipe in CI). Without one the test skips
/// with the reason printed, unless AUGER_REQUIRE_GPU=1 (set by .ci/run), where it fails.
pub fn gpu_or_skip(test: &str) -> Option<auger::backend::gpu::GpuStepper> {
    use auger::backend::gpu::{GpuContext, GpuStepper};
    match GpuContext::new().and_then(GpuStepper::new) {
        Ok(g) => {
            eprintln!("{test}: GPU backend on {}", g.ctx.adapter.label());
            Some(g)
        }
        Err(e) if std::env::var("AUGER_REQUIRE_GPU").as_deref() == Ok("1") => {
            panic!("{test}: AUGER_REQUIRE_GPU=1 but the GPU backend is unavailable: {e}")
        }
        Err(e) => {
            eprintln!("skipping {test}: {e} (set AUGER_REQUIRE_GPU=1 to make this a failure)");
            None
        }
    }
}

/// The `auger` binary under test (XDG_RUNTIME_DIR set, so the Vulkan loader stays quiet).
pub fn auger() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_auger"));
    c.env("XDG_RUNTIME_DIR", "/tmp");
    c
}

/// The stderr of a run that must fail (a non-zero exit), to assert on its message.
pub fn failure_text(o: &std::process::Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!o.status.success(), "expected a failure; stderr:\n{err}");
    err
}

/// Asserts that a run succeeded; on failure it shows the exit status, stdout and stderr.
pub fn assert_ok(o: &std::process::Output) {
    assert!(
        o.status.success(),
        "the command failed ({}).\n--- stdout:\n{}\n--- stderr:\n{}",
        o.status,
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Runs `tests/python/<script>` with `args` and parses its JSON, when Python has SALib (and
/// pyarrow, ...) installed. Without it the test skips with the reason printed, unless
/// AUGER_REQUIRE_PYTHON=1 (set by .ci/run, which installs them), where it fails.
pub fn python_reference(test: &str, script: &str, args: &[&str]) -> Option<serde_json::Value> {
    let out = std::process::Command::new("python3")
        .arg(format!("tests/python/{script}"))
        .args(args)
        .output();
    let required = std::env::var("AUGER_REQUIRE_PYTHON").as_deref() == Ok("1");
    match out {
        Ok(o) if o.status.success() => {
            Some(serde_json::from_slice(&o.stdout).expect("the reference script prints JSON"))
        }
        other => {
            let why = match other {
                Ok(o) => String::from_utf8_lossy(&o.stderr).trim().to_string(),
                Err(e) => e.to_string(),
            };
            if required {
                panic!("{test}: AUGER_REQUIRE_PYTHON=1 but {script} failed: {why}");
            }
            eprintln!("skipping {test}: {script} failed ({why}); set AUGER_REQUIRE_PYTHON=1 to make this a failure");
            None
        }
    }
}

/// Two factors and the pick-load noise: 16 · 5 = 80 short rods per grid point.
pub const SMALL_SENSITIVITY_SWEEP: &str = r#"
[sweep]
seed = 5
[overrides]
duration_s = 0.6
settle_s = 0.2
[random.wall_friction]
dist = "uniform"
low = 0.2
high = 0.4
[random.clearance_m]
dist = "uniform"
low = 0.045
high = 0.055
[spacing_study]
radius_limit_mm = 20.0
target_probability = 0.5
[sensitivity]
base_samples = 16
bootstrap = 200
outputs = ["max_radius_any_mm", "p2_max_radius_mm", "exceedance"]
"#;

/// Rods of 0.6 s observed after 0.2 s, each drawing its clearance: the tests' small sweeps.
pub const SHORT_RODS: &str = r#"[overrides]
duration_s = 0.6
settle_s = 0.2
[random.clearance_m]
dist = "uniform"
low = 0.045
high = 0.055
"#;

/// A small `optimize-spacing` file: 4, 8 and 12 m, rounds of 8 rods, at most 32.
pub fn optimize_small() -> String {
    format!(
        "[sweep]\nseed = 3\n{SHORT_RODS}[spacing_study]\nradius_limit_mm = 14.0\ntarget_probability = 0.3\n\
         [optimize]\nmin_spacing_m = 4.0\nmax_spacing_m = 12.0\nresolution_m = 4.0\nround = 8\nmax_rods = 32\nlookahead = 1\n"
    )
}

/// Writes `text` as `dir/name.toml` and runs `auger sweep` on it (CPU backend) into `dir/name`,
/// with `extra` flags.
pub fn sweep_text(
    dir: &std::path::Path,
    name: &str,
    text: &str,
    extra: &[&str],
) -> (std::process::Output, std::path::PathBuf) {
    command_on_text("sweep", dir, name, text, extra)
}

/// `sweep_text` for any subcommand that reads a sweep file (`optimize-spacing`, ...).
pub fn command_on_text(
    command: &str,
    dir: &std::path::Path,
    name: &str,
    text: &str,
    extra: &[&str],
) -> (std::process::Output, std::path::PathBuf) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let out = dir.join(name);
    let o = auger()
        .arg(command)
        .arg(&file)
        .args(["--backend", "cpu"])
        .args(extra)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    (o, out)
}

/// A calibration as `auger calibrate --quick` writes it, without its fingerprint (a file
/// without one is read as edited by hand).
pub fn quick_calibration() -> serde_json::Value {
    serde_json::json!({
        "specific_energy_ratio": 0.8636,
        "peak_axial_velocity_mm_s": 6.475,
        "iterations": 4,
        "field_steerability": 0.0288,
        "field_group4_depth_m": 27.0,
        "field_iterations": 3,
        "field_cylinder_area_m2": 7.0e-6
    })
}

/// Writes `text` beside `out` and runs it as a CPU sweep into `out` (with `--csv`).
pub fn run_sweep(text: &str, out: &std::path::Path) -> std::process::Output {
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

/// A JSON file, parsed.
pub fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A sweep whose second wall-stiffness level makes every rod diverge within its first steps.
pub const DIVERGING: &str = r#"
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
