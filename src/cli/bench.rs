//! `auger bench`: the table (or JSON) of backend throughput.

use anyhow::{bail, Result};

use auger::backend::{BackendChoice, Engine};
use auger::bench::{self, peak};

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Instance counts to run.
    #[arg(long, num_args = 1.., default_values_t = vec![1000u32, 10000])]
    pub instances: Vec<u32>,
    /// Rod discretisations (cells) to run.
    #[arg(long, num_args = 1.., default_values_t = vec![40u32])]
    pub cells: Vec<u32>,
    /// Steps per run.
    #[arg(long, default_value_t = 200)]
    pub steps: u32,
    /// Backends: cpu, gpu or both ("cpu,gpu"); a missing GPU drops its rows with a note.
    #[arg(long, default_value = "cpu,gpu")]
    pub backends: String,
    /// CPU worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: BenchArgs) -> Result<()> {
    // Phase two: the flags checked here, by the names the user typed.
    if a.steps < 2 {
        bail!("invalid --steps = {}: must be at least 2", a.steps);
    }
    if let Some(n) = a.instances.iter().find(|&&n| n == 0) {
        bail!("invalid --instances = {n}: must be at least 1");
    }
    let mut engines = vec![];
    for name in a.backends.split(',').map(str::trim) {
        let choice: BackendChoice = name
            .parse()
            .map_err(|why| anyhow::anyhow!("invalid --backend = {name}: {why}"))?;
        match choice {
            BackendChoice::Cpu => engines.push(Engine::cpu(a.threads)),
            BackendChoice::Gpu => match Engine::select(BackendChoice::Gpu, a.threads, &|_| {}) {
                Ok(e) => engines.push(e),
                Err(e) => eprintln!("no gpu rows: {e}"),
            },
            BackendChoice::Auto => bail!("invalid --backends = {name}: expected cpu and/or gpu"),
        }
    }
    let peak = peak::measure_cpu_peak(0.5);
    let mut rows = vec![];
    for &cells in &a.cells {
        for &n in &a.instances {
            for e in &engines {
                let row = bench::measure(e, n, cells, a.steps)?;
                if !a.json {
                    eprintln!(
                        "{} {} instances × {} cells: {:.3e} instance-steps/s",
                        row.backend, n, cells, row.instance_steps_per_s
                    );
                }
                rows.push(row);
            }
        }
    }
    let ratios = bench::ratios(&rows);
    if a.json {
        let v = serde_json::json!({
            "rows": rows,
            "gpu_cpu_ratio": ratios,
            "cpu_peak": peak,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "{:<4} {:<58} {:>9} {:>5} {:>6} {:>9} {:>14} {:>9} {:>8} {:>7}",
        "",
        "device",
        "instances",
        "cells",
        "steps",
        "wall s",
        "inst-steps/s",
        "flop/step",
        "GFLOP/s",
        "% peak"
    );
    for r in &rows {
        let pct = match (&peak, r.backend.as_str()) {
            (Some(p), "cpu") => format!("{:.1}", 100.0 * r.gflops / p.gflops),
            _ => "n/a".into(),
        };
        println!(
            "{:<4} {:<58} {:>9} {:>5} {:>6} {:>9.3} {:>14.4e} {:>9} {:>8.2} {:>7}",
            r.backend,
            truncate(&r.device, 58),
            r.instances,
            r.cells,
            r.steps,
            r.wall_s,
            r.instance_steps_per_s,
            r.flops_per_instance_step,
            r.gflops,
            pct
        );
    }
    for q in &ratios {
        println!(
            "gpu/cpu ratio, {} instances × {} cells: {:.3}",
            q.instances, q.cells, q.ratio
        );
    }
    match &peak {
        Some(p) => println!(
            "cpu peak (measured, {} FMA on {} threads): {:.1} GFLOP/s",
            p.unit, p.threads, p.gflops
        ),
        None => println!("cpu peak: no FMA unit detected, % of peak not given"),
    }
    Ok(())
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        s.chars().take(n - 1).collect::<String>() + "…"
    }
}
