//! What the command line does with its input: negative numbers reach the fields' own checks,
//! the help describes every argument with its default, and no driver noise reaches stderr.

mod common;

use common::{assert_ok, auger};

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
