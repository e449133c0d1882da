//! A sweep killed with SIGKILL at several points and resumed with `--resume` writes the
//! uninterrupted run's outputs byte for byte; resuming another sweep's checkpoint is refused.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use common::{assert_ok, auger};

/// 2 grid points × 150 rods in chunks of 50: six checkpoints.
fn sweep_text(seed: u32) -> String {
    format!(
        "[sweep]\ninstances = 150\nseed = {seed}\n{}[grid]\nhardness_f = [4.65, 2.7]\n",
        common::SHORT_RODS
    )
}

fn command(file: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = auger();
    c.args(["sweep", file.to_str().unwrap(), "--backend", "cpu"])
        .args(["--checkpoint-every", "50", "--out"])
        .arg(out)
        .args(extra);
    c
}

fn chunks_done(out: &Path) -> usize {
    std::fs::read_to_string(out.join("checkpoint/progress.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .map_or(0, |v| v["chunks"].as_array().map_or(0, Vec::len))
}

/// Starts the sweep and SIGKILLs it once `chunks` chunks are checkpointed (or, with None,
/// after `after`); returns whether it was killed before it finished.
fn kill_at(file: &Path, out: &Path, chunks: Option<usize>, after: Duration) -> bool {
    let mut child = command(file, out, &[])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        let due = match chunks {
            Some(k) => chunks_done(out) >= k,
            None => start.elapsed() >= after,
        };
        if due {
            child.kill().unwrap();
            child.wait().unwrap();
            return true;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn outputs(out: &Path) -> Vec<(String, Vec<u8>)> {
    [
        "results.json",
        "instances.parquet",
        "manifest.json",
        "exceedance.svg",
    ]
    .iter()
    .map(|n| (n.to_string(), std::fs::read(out.join(n)).unwrap()))
    .collect()
}

fn failure(o: &Output) -> String {
    assert!(!o.status.success());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_sweep_killed_anywhere_resumes_to_the_uninterrupted_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, sweep_text(5)).unwrap();
    let whole = dir.path().join("whole");
    let o = command(&file, &whole, &[]).output().unwrap();
    assert_ok(&o);
    assert!(
        !whole.join("checkpoint").exists(),
        "a finished run removes its checkpoint"
    );
    let reference = outputs(&whole);
    // Points from the time the whole run took, spread by a seeded draw.
    let took = {
        let start = Instant::now();
        assert_ok(
            &command(&file, &dir.path().join("timing"), &[])
                .output()
                .unwrap(),
        );
        start.elapsed()
    };
    let mut x = 0x2545_f491_u64;
    let mut fraction = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        0.1 + 0.8 * ((x >> 11) as f64 / (1u64 << 53) as f64)
    };
    let mut points: Vec<(String, Option<usize>, Duration)> = vec![
        ("after 1 chunk".into(), Some(1), Duration::ZERO),
        ("after 4 chunks".into(), Some(4), Duration::ZERO),
        // Every chunk done: killed while joining them or writing the outputs.
        ("after the last chunk".into(), Some(6), Duration::ZERO),
    ];
    for _ in 0..2 {
        let t = took.mul_f64(fraction());
        points.push((format!("at {t:?}"), None, t));
    }
    let mut resumed = 0;
    for (k, (label, chunks, after)) in points.into_iter().enumerate() {
        let out = dir.path().join(format!("killed-{k}"));
        let killed = kill_at(&file, &out, chunks, after);
        let done_before = chunks_done(&out);
        let o = command(&file, &out, &["--resume"]).output().unwrap();
        assert_ok(&o);
        let err = String::from_utf8_lossy(&o.stderr);
        if killed && done_before > 0 {
            resumed += 1;
            assert!(
                err.contains(&format!("resumed: {} of 300 instances", done_before * 50)),
                "{label}: {err}"
            );
        }
        for ((name, a), (_, b)) in reference.iter().zip(outputs(&out)) {
            assert!(
                *a == b,
                "{label}: {name} differs from the uninterrupted run's"
            );
        }
        assert!(!out.join("checkpoint").exists());
    }
    assert!(
        resumed >= 3,
        "only {resumed} kills left a checkpoint to resume"
    );
}

#[test]
fn resuming_another_sweeps_checkpoint_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    std::fs::write(&a, sweep_text(5)).unwrap();
    // The same file with another seed.
    std::fs::write(&b, sweep_text(6)).unwrap();
    let out: PathBuf = dir.path().join("o");
    assert!(kill_at(&a, &out, Some(1), Duration::ZERO));
    let err = failure(&command(&b, &out, &["--resume"]).output().unwrap());
    assert!(err.contains("invalid --resume"), "{err}");
    assert!(err.contains("fingerprint"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    // Another shard of the right sweep.
    let err = failure(
        &command(&a, &out, &["--resume", "--shard", "1/2"])
            .output()
            .unwrap(),
    );
    assert!(err.contains("it holds shard 0/1"), "{err}");
    // The right one continues.
    assert_ok(&command(&a, &out, &["--resume"]).output().unwrap());
}

#[test]
fn a_damaged_checkpoint_chunk_is_run_again() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("s.toml");
    std::fs::write(&file, sweep_text(8)).unwrap();
    let whole = dir.path().join("whole");
    assert_ok(&command(&file, &whole, &[]).output().unwrap());
    let out = dir.path().join("o");
    assert!(kill_at(&file, &out, Some(2), Duration::ZERO));
    // One byte of the first chunk changed, as a failing disk might.
    let chunk = out.join("checkpoint/0000000000-0000000050.parquet");
    let mut bytes = std::fs::read(&chunk).unwrap();
    let middle = bytes.len() / 2;
    bytes[middle] ^= 0x10;
    std::fs::write(&chunk, bytes).unwrap();
    let o = command(&file, &out, &["--resume"]).output().unwrap();
    assert_ok(&o);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("does not match its checksum; running instances 0..50 again"),
        "{err}"
    );
    for ((name, a), (_, b)) in outputs(&whole).iter().zip(outputs(&out)) {
        assert!(*a == b, "{name} differs from the uninterrupted run's");
    }
}
