//! `auger slurm`: a sweep as one Slurm job array of shard tasks plus a merge job chained with
//! `--dependency=afterok`. Each shard writes its own folder under OUT/shards; the merge writes
//! OUT/results.json. Nothing here talks to Slurm but `sbatch`, so any site options pass through.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};

use auger::output::atomic;
use auger::sweep;

#[derive(clap::Args, Debug)]
pub struct SlurmArgs {
    /// The sweep file; a copy in OUT is what the tasks run, so later edits cannot reach them.
    pub file: PathBuf,
    /// Number of shards (array tasks).
    #[arg(long)]
    pub shards: u32,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Output folder: shards/, logs/, slurm/ and the merged results.json.
    #[arg(long, default_value = "out/slurm")]
    pub out: PathBuf,
    /// Extra sbatch option for every job (repeatable), e.g. --sbatch-arg=--account=proj.
    #[arg(long = "sbatch-arg", value_name = "ARG", allow_hyphen_values = true)]
    pub sbatch_args: Vec<String>,
    /// Extra sbatch option for the shard tasks only, e.g. --shard-sbatch-arg=--gres=gpu:1.
    #[arg(
        long = "shard-sbatch-arg",
        value_name = "ARG",
        allow_hyphen_values = true
    )]
    pub shard_sbatch_args: Vec<String>,
    /// Submit only these shard indices (comma-separated), e.g. to rerun failed ones.
    #[arg(long)]
    pub only: Option<String>,
    /// Backend of the shard tasks.
    #[arg(long, default_value = "auto")]
    pub backend: auger::backend::BackendChoice,
    /// Threads per shard task (0: all the task's cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Block until the merge job ends (sbatch --wait); fails if it fails.
    #[arg(long)]
    pub wait: bool,
    /// Print the sbatch commands and write the scripts without submitting.
    #[arg(long)]
    pub dry_run: bool,
}

/// Phase two of `--only`: the shard indices to (re)submit, each below `shards`.
fn shard_list(only: Option<&str>, shards: u32) -> Result<Vec<u32>> {
    let Some(text) = only else {
        return Ok((0..shards).collect());
    };
    let mut out = vec![];
    for part in text.split(',').map(str::trim) {
        let i: u32 = part.parse().ok().filter(|&i| i < shards).with_context(|| {
            format!("invalid --only = {text}: {part:?} is not a shard index below {shards}")
        })?;
        out.push(i);
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

fn quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn absolute(p: &Path) -> Result<PathBuf> {
    Ok(if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir()?.join(p)
    })
}

pub fn run(a: SlurmArgs) -> Result<()> {
    if a.shards == 0 {
        bail!("invalid --shards = 0: must be at least 1");
    }
    // Fail here, not in N array tasks, on a bad sweep file or backend.
    let plan = sweep::load_for(&a.file, sweep::sections::Reader::Sweep)?;
    if plan.file.stopping.is_some() {
        bail!(
            "invalid sweep file {}: a [stopping] sweep decides its size as it runs and cannot be cut into shards; run it with auger sweep",
            a.file.display()
        );
    }
    if a.shards > plan.total_instances() {
        bail!(
            "invalid --shards = {}: the sweep has only {} instances",
            a.shards,
            plan.total_instances()
        );
    }
    let indices = shard_list(a.only.as_deref(), a.shards)?;
    let exe = std::env::current_exe().context("locating the auger binary")?;
    let out = absolute(&a.out)?;
    let scripts = out.join("slurm");
    for d in [&out, &out.join("shards"), &out.join("logs"), &scripts] {
        atomic::ensure_dir(d)?;
    }
    let file = submitted_copy(&a.file, &out, &plan.fingerprint, a.only.is_some())?;
    // An earlier submission's merged result must not pass for this one's while it runs.
    drop(auger::output::outdir::OutDir::claim(&out)?);
    // A new submission starts its shards afresh: an earlier one's checkpoints (another sweep,
    // or the same one) are not resumed. Reruns with --only keep theirs.
    if a.only.is_none() {
        if let Ok(entries) = std::fs::read_dir(out.join("shards")) {
            for entry in entries.flatten() {
                auger::sweep::stream::remove_checkpoint(&entry.path())?;
            }
        }
    }
    let shard_script = format!(
        "#!/bin/bash\n\
         # One shard of {file} per array task (written by auger slurm).\n\
         #SBATCH --job-name=auger-shard\n\
         #SBATCH --output={logs}/shard-%a.out\n\
         #SBATCH --open-mode=append\n\
         # A preempted or failed node's task is requeued; --resume continues from its checkpoint.\n\
         #SBATCH --requeue\n\
         set -euo pipefail\n\
         i=$SLURM_ARRAY_TASK_ID\n\
         exec {exe} sweep {file_q} --shard \"$i/{n}\" --backend {backend} --threads {threads} \
         --expect-fingerprint {fp} --resume --out {shards_q}/shard-\"$i\"\n",
        file = file.display(),
        logs = out.join("logs").display(),
        exe = quote(&exe.to_string_lossy()),
        file_q = quote(&file.to_string_lossy()),
        n = a.shards,
        fp = plan.fingerprint,
        backend = a.backend,
        threads = a.threads,
        shards_q = quote(&out.join("shards").to_string_lossy()),
    );
    let merge_script = format!(
        "#!/bin/bash\n\
         # Merges the shards of {file} (written by auger slurm); refuses if any is missing.\n\
         # Exactly this submission's {n} shard folders: leftovers of another shard count stay out.\n\
         #SBATCH --job-name=auger-merge\n\
         #SBATCH --output={logs}/merge.out\n\
         set -euo pipefail\n\
         exec {exe} merge {shards_q}/shard-{{0..{last}}} --out {out_q}\n",
        file = file.display(),
        logs = out.join("logs").display(),
        exe = quote(&exe.to_string_lossy()),
        shards_q = quote(&out.join("shards").to_string_lossy()),
        n = a.shards,
        last = a.shards - 1,
        out_q = quote(&out.to_string_lossy()),
    );
    let shard_path = scripts.join("shard.sbatch");
    let merge_path = scripts.join("merge.sbatch");
    std::fs::write(&shard_path, shard_script)?;
    std::fs::write(&merge_path, merge_script)?;
    let array = indices
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(",");
    let mut common = vec![];
    if let Some(p) = &a.partition {
        common.push(format!("--partition={p}"));
    }
    common.extend(a.sbatch_args.iter().cloned());
    let mut shard_cmd: Vec<String> = vec!["--parsable".into(), format!("--array={array}")];
    shard_cmd.extend(common.iter().cloned());
    shard_cmd.extend(a.shard_sbatch_args.iter().cloned());
    shard_cmd.push(shard_path.to_string_lossy().into());
    if a.dry_run {
        println!("sbatch {}", shard_cmd.join(" "));
        println!(
            "sbatch --parsable --dependency=afterok:<array job> {}{}",
            if a.wait { "--wait " } else { "" },
            common
                .iter()
                .chain([&merge_path.to_string_lossy().to_string()])
                .cloned()
                .collect::<Vec<_>>()
                .join(" ")
        );
        return Ok(());
    }
    let array_job = sbatch(&shard_cmd)?;
    println!(
        "submitted shards {array} of {} as job array {array_job}",
        a.shards
    );
    let mut merge_cmd: Vec<String> = vec![
        "--parsable".into(),
        format!("--dependency=afterok:{array_job}"),
    ];
    if a.wait {
        merge_cmd.push("--wait".into());
    }
    merge_cmd.extend(common);
    merge_cmd.push(merge_path.to_string_lossy().into());
    if a.wait {
        println!("merge job submitted after {array_job}; waiting for it");
    }
    let merge_job = sbatch(&merge_cmd).map_err(|e| {
        e.context(format!(
            "the merge did not complete: see {} and {}; rerun failed shards with --only",
            out.join("logs/merge.out").display(),
            out.join("logs").display()
        ))
    })?;
    println!(
        "merge job {merge_job} (afterok:{array_job}) writes {}",
        out.join("results.json").display()
    );
    if a.only.is_some() {
        println!("an earlier merge job still waiting on failed shards never runs: scancel it");
    }
    Ok(())
}

/// The sweep file the tasks run: a copy in `out/sweep.toml`, written at submission, so an edit
/// of the original after submission cannot reach the shards that have not started. A rerun of
/// failed shards (`--only`) keeps the copy, and refuses if the file now differs from it.
fn submitted_copy(file: &Path, out: &Path, fingerprint: &str, rerun: bool) -> Result<PathBuf> {
    let copy = out.join("sweep.toml");
    if rerun && copy.exists() {
        let submitted = sweep::load(&copy)?;
        if submitted.fingerprint != fingerprint {
            bail!(
                "invalid --only: {} differs from the sweep the other shards ran ({}, fingerprint {} against {fingerprint}); submit it whole into a fresh --out",
                file.display(),
                copy.display(),
                submitted.fingerprint
            );
        }
        return Ok(copy);
    }
    let text = std::fs::read(file).with_context(|| format!("reading {}", file.display()))?;
    atomic::write(&copy, &text)?;
    Ok(copy)
}

/// Runs sbatch and returns the job id it prints with --parsable ("id" or "id;cluster").
fn sbatch(args: &[String]) -> Result<String> {
    let out = Command::new("sbatch")
        .args(args)
        .output()
        .context("running sbatch (is Slurm's client installed and on PATH?)")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        bail!(
            "sbatch {} failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let id = stdout
        .lines()
        .last()
        .and_then(|l| l.split(';').next())
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .with_context(|| format!("sbatch printed no job id: {stdout:?}"))?;
    Ok(id.to_string())
}
