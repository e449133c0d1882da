//! `auger slurm` without a cluster: the scripts and sbatch commands it would submit, and bad
//! input. The real submission runs in CI on a single-node Slurm (.ci/slurm-test.sh).

mod common;

use common::auger;

#[test]
fn dry_run_writes_an_array_script_and_an_afterok_merge() {
    let dir = tempfile::tempdir().unwrap();
    let out = auger()
        .args([
            "slurm",
            "sweeps/smoke.toml",
            "--shards",
            "4",
            "--partition",
            "batch",
        ])
        .args([
            "--sbatch-arg=--account=proj",
            "--shard-sbatch-arg=--gres=gpu:1",
        ])
        .args(["--only", "3,1", "--dry-run", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    common::assert_ok(&out);
    let text = String::from_utf8_lossy(&out.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0].contains("--array=1,3"), "{text}");
    assert!(
        lines[0].contains("--partition=batch --account=proj --gres=gpu:1"),
        "{text}"
    );
    assert!(lines[1].contains("--dependency=afterok:"), "{text}");
    assert!(
        lines[1].contains("--account=proj") && !lines[1].contains("--gres"),
        "{text}"
    );
    let shard = std::fs::read_to_string(dir.path().join("slurm/shard.sbatch")).unwrap();
    assert!(shard.contains("--shard \"$i/4\""), "{shard}");
    assert!(shard.contains("/shards'/shard-\"$i\""), "{shard}");
    assert!(shard.contains("/sweep.toml' --shard"), "{shard}");
    assert!(shard.contains("--expect-fingerprint "), "{shard}");
    // A preempted task is requeued and continues from its checkpoint.
    assert!(shard.contains("#SBATCH --requeue"), "{shard}");
    assert!(shard.contains(" --resume "), "{shard}");
    let merge = std::fs::read_to_string(dir.path().join("slurm/merge.sbatch")).unwrap();
    assert!(
        merge.contains(" merge ") && merge.contains("/shards'/shard-{0..3}"),
        "{merge}"
    );
}

/// Runs a written sbatch script as Slurm would run array task `task` (the `#SBATCH` lines are
/// comments to bash).
fn run_script(script: &std::path::Path, task: u32) -> std::process::Output {
    std::process::Command::new("bash")
        .arg(script)
        .env("SLURM_ARRAY_TASK_ID", task.to_string())
        .env("XDG_RUNTIME_DIR", "/tmp")
        .output()
        .unwrap()
}

#[test]
fn tasks_run_the_submitted_copy_and_merge_only_this_submissions_shards() {
    let dir = tempfile::tempdir().unwrap();
    let original = dir.path().join("mine.toml");
    std::fs::copy("sweeps/smoke.toml", &original).unwrap();
    let out = dir.path().join("run");
    // An earlier submission's checkpoint (unreadable as this sweep's): a new submission clears
    // it, so its tasks' --resume starts afresh instead of refusing.
    let earlier = out.join("shards/shard-0/checkpoint");
    std::fs::create_dir_all(&earlier).unwrap();
    std::fs::write(earlier.join("progress.json"), "{}").unwrap();
    let o = auger()
        .args(["slurm"])
        .arg(&original)
        .args(["--shards", "2", "--backend", "cpu", "--dry-run", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    common::assert_ok(&o);
    // Edited after submission: the tasks do not see it.
    std::fs::write(&original, "[sweep]\ninstances = 1\n").unwrap();
    // A shard left by an earlier submission with another shard count.
    let stale = out.join("shards/shard-5");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("manifest.json"), "{}").unwrap();
    assert!(!earlier.exists(), "the earlier checkpoint is cleared");
    for task in 0..2 {
        common::assert_ok(&run_script(&out.join("slurm/shard.sbatch"), task));
    }
    // Task 1 requeued after it finished: it runs again, to the same part.
    let part = std::fs::read(out.join("shards/shard-1/instances.parquet")).unwrap();
    common::assert_ok(&run_script(&out.join("slurm/shard.sbatch"), 1));
    assert_eq!(
        part,
        std::fs::read(out.join("shards/shard-1/instances.parquet")).unwrap()
    );
    common::assert_ok(&run_script(&out.join("slurm/merge.sbatch"), 0));
    let res: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    let smoke = auger::sweep::load(std::path::Path::new("sweeps/smoke.toml")).unwrap();
    assert_eq!(res["fingerprint"], smoke.fingerprint.as_str());

    // The copy itself edited: a task refuses to run a sweep other than the submitted one.
    let copy = out.join("sweep.toml");
    let text = std::fs::read_to_string(&copy).unwrap();
    std::fs::write(&copy, text.replace("seed = ", "seed = 9")).unwrap();
    let o = run_script(&out.join("slurm/shard.sbatch"), 0);
    let err = common::failure_text(&o);
    assert!(err.contains("fingerprint"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

#[test]
fn bad_slurm_input_is_one_line_naming_the_field() {
    for (args, needle) in [
        (vec!["--shards", "0"], "invalid --shards = 0"),
        (vec!["--shards", "4", "--only", "4"], "invalid --only = 4"),
        (vec!["--shards", "100000"], "invalid --shards = 100000"),
        (
            vec!["--shards", "2", "--backend", "tpu"],
            "invalid --backend = tpu",
        ),
    ] {
        let out = auger()
            .args([
                "slurm",
                "sweeps/smoke.toml",
                "--dry-run",
                "--out",
                "/tmp/auger-slurm-bad",
            ])
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    }
}
