//! `auger sweep` and `auger merge`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Result;

use auger::report::{atomic, results};
use auger::sweep::{self, run, Shard, SweepPlan};

pub struct SweepArgs {
    pub file: PathBuf,
    pub backend: String,
    pub instances: Option<u32>,
    pub threads: usize,
    pub shard: Option<String>,
    pub out: PathBuf,
}

pub fn run(a: SweepArgs) -> Result<()> {
    let shard = a
        .shard
        .as_deref()
        .map(Shard::parse)
        .transpose()?
        .unwrap_or(Shard { index: 0, count: 1 });
    let mut plan = sweep::load(&a.file)?;
    if let Some(n) = a.instances {
        let mut file = plan.file.clone();
        file.sweep.instances = n as i64;
        plan = SweepPlan::new(file)?;
    }
    let total = plan.total_instances();
    let range = shard.range(total);
    let count = (range.end - range.start) as u64;
    let start = std::time::Instant::now();
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = indicatif::ProgressBar::new(count);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} instances  {per_sec}  ETA {eta}",
            )
            .expect("template"),
        );
        b
    });
    let step = (count / 10).max(1);
    let last = std::sync::atomic::AtomicU64::new(0);
    let progress = |n: u64| match &bar {
        Some(b) => b.set_position(n),
        None => {
            let prev = last.load(std::sync::atomic::Ordering::Relaxed);
            if n / step > prev / step || n == count {
                last.store(n, std::sync::atomic::Ordering::Relaxed);
                eprintln!(
                    "{n}/{count} instances, {:.1} s",
                    start.elapsed().as_secs_f64()
                );
            }
        }
    };
    let engine = super::engine(&a.backend, a.threads)?;
    let records = run::run_range(&plan, range.clone(), &engine, &progress)?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let wall = start.elapsed().as_secs_f64();
    atomic::ensure_dir(&a.out)?;
    let shard_file = results::ShardFile {
        fingerprint: plan.fingerprint.clone(),
        sweep: plan.file.clone(),
        shard,
        total_instances: total,
        first: range.start,
        end: range.end,
        records,
    };
    atomic::write_json(&a.out.join("shard.json"), &shard_file)?;
    let steps = plan.base.steps() as f64 * count as f64;
    eprintln!(
        "ran {count} instances ({} steps each) in {wall:.2} s: {:.3e} instance-steps/s on the {} backend ({})",
        plan.base.steps(),
        steps / wall,
        engine.kind(),
        engine.device()
    );
    if shard.count == 1 {
        let res = results::write_complete(&a.out, &plan, &shard_file.records)?;
        print_summary(&res, &a.out);
    } else {
        println!(
            "shard {}/{} written to {}; merge all shards with `auger merge`",
            shard.index,
            shard.count,
            a.out.display()
        );
    }
    Ok(())
}

pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<()> {
    let (file, records) = results::merge_shards(None, dirs)?;
    let plan = SweepPlan::new(file)?;
    atomic::ensure_dir(out)?;
    let res = results::write_complete(out, &plan, &records)?;
    print_summary(&res, out);
    Ok(())
}

fn print_summary(res: &serde_json::Value, out: &Path) {
    println!("wrote {}", out.join("results.json").display());
    for g in res["groups"].as_array().into_iter().flatten() {
        println!(
            "f = {:<5} spacing {:<5} n = {:<5} max radius mean (mm) {}  b = {}",
            g["hardness_f"],
            g["spacing_m"]
                .as_f64()
                .map_or("none".into(), |s| s.to_string()),
            g["instances"],
            g["max_radius_mm"]["mean"],
            g["fit"]["b_per_m"]
        );
    }
    for s in res["spacing_study"].as_array().into_iter().flatten() {
        println!(
            "f = {}: spacings {} exceedance {} → recommended {} (jump rule {})",
            s["hardness_f"],
            s["spacings_m"],
            s["exceedance_probability"],
            s["recommended_spacing_m"],
            s["jump_rule_spacing_m"]
        );
    }
}
