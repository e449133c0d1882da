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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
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
    let merge = std::fs::read_to_string(dir.path().join("slurm/merge.sbatch")).unwrap();
    assert!(
        merge.contains(" merge ") && merge.contains("/shards'/shard-*"),
        "{merge}"
    );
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
