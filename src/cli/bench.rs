//! `auger bench`: the table (or JSON) of backend throughput.

use anyhow::{bail, Result};

use auger::backend::{BackendChoice, Engine};
use auger::low_level::bench::{self, bandwidth, peak, BenchRow, Roofline};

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
    /// Step with the axial load's geometric stiffness (true, the default) or without it.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub geometric_stiffness: bool,
    /// The bit–coal law: depth_of_cut (the default), prescribed or rate.
    #[arg(long, default_value = "depth_of_cut")]
    pub bit_law: String,
    /// Step with the explicit friction of the builds before (implicit_friction = false).
    #[arg(long)]
    pub explicit_friction: bool,
    /// Tune the GPU first: measure the step at every workgroup size and steps per dispatch on
    /// the largest --instances and the first --cells, then run the GPU rows at the fastest;
    /// the JSON's `tuning` holds every row and the best (what AUGER_GPU_TUNING reads).
    #[arg(long)]
    pub tune: bool,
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
    let bit_law: auger::model::params::BitLaw =
        serde_json::from_value(serde_json::Value::String(a.bit_law.clone())).map_err(|_| {
            anyhow::anyhow!(
                "invalid --bit-law = {}: expected depth_of_cut, prescribed or rate",
                a.bit_law
            )
        })?;
    // Every rod and size before the machine is measured.
    for &cells in &a.cells {
        bench::bench_params(cells, a.steps).map_err(|e| match e {
            auger::Error::Invalid { reason, .. } => {
                anyhow::anyhow!("invalid --cells = {cells}: {reason}")
            }
            other => other.into(),
        })?;
    }
    let largest = a.instances.iter().copied().max().unwrap_or(0) as u64;
    let need =
        auger::sweep::estimate::BASE_BYTES + largest * auger::sweep::estimate::BYTES_PER_INSTANCE;
    use auger::sweep::estimate::{available_memory, memory_shortfall};
    if let Some((need, have)) = memory_shortfall(need, available_memory()) {
        bail!(
            "invalid --instances = {largest}: needs about {need:.1} GB of memory, this machine has {have:.1} GB available"
        );
    }
    let mut engines = vec![];
    for name in a.backends.split(',').map(str::trim) {
        let choice: BackendChoice = name
            .parse()
            .map_err(|why| anyhow::anyhow!("invalid --backend = {name}: {why}"))?;
        match choice {
            BackendChoice::Cpu => engines.push(Engine::cpu(a.threads)),
            BackendChoice::Gpu => {
                match Engine::select(BackendChoice::Gpu, a.threads, &auger::progress::Quiet) {
                    Ok(e) => engines.push(e),
                    Err(e) => eprintln!("no gpu rows: {e}"),
                }
            }
            BackendChoice::Auto => bail!("invalid --backends = {name}: expected cpu and/or gpu"),
        }
    }
    let mut tuning = None;
    if a.tune {
        let Some(at) = engines.iter().position(|e| e.is_gpu()) else {
            bail!("invalid --tune: it tunes the gpu backend, and --backends = {} runs none (or no adapter was found)", a.backends);
        };
        let cells = a.cells[0];
        let quiet = a.json;
        let sweep = bench::tune(largest as u32, cells, a.steps, &|r| {
            if !quiet {
                eprintln!(
                    "tuning: workgroup {:>3}, {} steps per dispatch: {:.3e} instance-steps/s",
                    r.workgroup_size,
                    r.steps_per_dispatch
                        .map_or("adaptive".to_string(), |s| s.to_string()),
                    r.instance_steps_per_s
                );
            }
        })?;
        engines[at] = Engine::gpu_tuned(sweep.best)?;
        tuning = Some(sweep);
    }
    let peak = peak::measure_cpu_peak(0.5);
    let cache = bandwidth::measure_cache_bandwidth(0.3);
    let mut rows = vec![];
    for &cells in &a.cells {
        for &n in &a.instances {
            for e in &engines {
                let row = bench::measure(
                    e,
                    n,
                    cells,
                    a.steps,
                    bench::StepModel {
                        bit_law,
                        geometric: a.geometric_stiffness,
                        implicit: !a.explicit_friction,
                    },
                )?;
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
    let bounds = roofline_bounds(&rows, &rooflines(&peak, &cache));
    if a.json {
        let v = serde_json::json!({
            "rows": rows,
            "gpu_cpu_ratio": ratios,
            "cpu_peak": peak,
            "cpu_cache_bandwidth": cache,
            "roofline_bounds": bounds,
            "tuning": tuning,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!(
        "{:<4} {:<58} {:>9} {:>5} {:>6} {:>9} {:>14} {:>9} {:>8} {:>7} {:>8} {:>6} {:>7}",
        "",
        "device",
        "instances",
        "cells",
        "steps",
        "wall s",
        "inst-steps/s",
        "flop/step",
        "GFLOP/s",
        "% peak",
        "B/step",
        "flop/B",
        "GB/s"
    );
    for r in &rows {
        let pct = match (&peak, r.backend.as_str()) {
            (Some(p), "cpu") => format!("{:.1}", 100.0 * r.gflops / p.gflops),
            _ => "n/a".into(),
        };
        println!(
            "{:<4} {:<58} {:>9} {:>5} {:>6} {:>9.3} {:>14.4e} {:>9} {:>8.2} {:>7} {:>8.0} {:>6.2} {:>7.1}",
            r.backend,
            truncate(&r.device, 58),
            r.instances,
            r.cells,
            r.steps,
            r.wall_s,
            r.instance_steps_per_s,
            r.flops_per_instance_step,
            r.gflops,
            pct,
            r.bytes_per_instance_step,
            r.flops_per_byte,
            r.gb_per_s
        );
    }
    for q in &ratios {
        println!(
            "gpu/cpu ratio, {} instances × {} cells: {:.3}",
            q.instances, q.cells, q.ratio
        );
    }
    if let Some(t) = &tuning {
        println!(
            "gpu tuning on {}: best workgroup {}, {} steps per dispatch (of {} configurations)",
            t.device,
            t.best.workgroup_size,
            t.best
                .steps_per_dispatch
                .map_or("adaptive".to_string(), |s| s.to_string()),
            t.rows.len()
        );
    }
    match &peak {
        Some(p) => println!(
            "cpu peak (measured, {} FMA on {} threads): {:.1} GFLOP/s",
            p.unit, p.threads, p.gflops
        ),
        None => println!("cpu peak: no FMA unit detected, % of peak not given"),
    }
    for c in &cache {
        println!(
            "cpu {} bandwidth (measured, {} triad on {} threads, {} KiB each): {:.1} GB/s",
            c.level,
            c.unit,
            c.threads,
            c.bytes_per_thread >> 10,
            c.gb_per_s
        );
    }
    for b in &bounds {
        println!(
            "roofline, {} count at {} cells ({:.0} B, {} flop per instance-step) on {} ({}): {:.3e} instance-steps/s",
            b.backend, b.cells, b.bytes_per_instance_step, b.flops_per_instance_step, b.device, b.source, b.bound_instance_steps_per_s
        );
    }
    Ok(())
}

/// The devices a row's count is bounded on: this CPU's measured L1 and L2 (with its FMA peak)
/// for CPU rows, data-sheet GPUs for GPU rows.
fn rooflines(
    peak: &Option<peak::CpuPeak>,
    cache: &[bandwidth::Bandwidth],
) -> Vec<(String, Roofline)> {
    let mut out = vec![];
    if let Some(p) = peak {
        for c in cache {
            out.push((
                "cpu".to_string(),
                Roofline {
                    device: format!("this CPU, {} ({}), {} threads", c.level, c.unit, c.threads),
                    source: "measured".into(),
                    gb_per_s: c.gb_per_s,
                    gflops: p.gflops,
                },
            ));
        }
    }
    for g in bench::data_sheet_gpus() {
        out.push(("gpu".to_string(), g));
    }
    out
}

/// One roofline bound of one (backend, cells) the run measured.
#[derive(serde::Serialize)]
struct Bound {
    backend: String,
    cells: u32,
    device: String,
    source: String,
    bytes_per_instance_step: f64,
    flops_per_instance_step: u64,
    bound_instance_steps_per_s: f64,
}

fn roofline_bounds(rows: &[BenchRow], lines: &[(String, Roofline)]) -> Vec<Bound> {
    let mut out: Vec<Bound> = vec![];
    for r in rows {
        if out
            .iter()
            .any(|b| b.backend == r.backend && b.cells == r.cells)
        {
            continue;
        }
        for (backend, line) in lines.iter().filter(|(b, _)| *b == r.backend) {
            out.push(Bound {
                backend: backend.clone(),
                cells: r.cells,
                device: line.device.clone(),
                source: line.source.clone(),
                bytes_per_instance_step: r.bytes_per_instance_step,
                flops_per_instance_step: r.flops_per_instance_step,
                bound_instance_steps_per_s: line
                    .bound(r.bytes_per_instance_step, r.flops_per_instance_step as f64),
            });
        }
    }
    out
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        s.chars().take(n - 1).collect::<String>() + "…"
    }
}
