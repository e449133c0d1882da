//! Subcommands: raw flags (clap) first, then validated library inputs, then the call.

use anyhow::{Context, Result};
use auger::backend::{BackendChoice, Engine};
use clap::{Parser, Subcommand};

mod bench;
mod convergence;
mod drill;
mod info;
mod optimize;
mod progress;
mod reproduce;
mod simulate;
mod slurm;
mod statics;
mod sweep;

#[derive(Parser, Debug)]
#[command(
    name = "auger",
    version,
    about = "Monte Carlo sweeps of auger drill-rod vibration"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Flags that pick and change the rod parameters, shared by the commands that run one rod.
#[derive(clap::Args, Debug, Clone)]
pub struct RodArgs {
    /// Parameter preset: paper (steel's G), as-printed (Table 1's printed G) or steel (= paper).
    #[arg(long, default_value = "paper")]
    pub preset: String,
    /// Coal hardness (Protodyakonov f) [default: the preset's, 4.65].
    #[arg(long, allow_negative_numbers = true)]
    pub hardness: Option<f64>,
    /// Stabilizer spacing in m, or "none" [default: the preset's, none].
    #[arg(long, allow_negative_numbers = true)]
    pub spacing: Option<String>,
    /// Simulated time in s [default: the preset's, 10].
    #[arg(long, allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Time step in s [default: the preset's, 2e-4]; refused above the rod's step limit.
    #[arg(long, allow_negative_numbers = true)]
    pub dt: Option<f64>,
    /// Run even with a step above the limit that resolves the contact and friction (experts:
    /// the results are then not converged in Δt).
    #[arg(long)]
    pub allow_coarse_dt: bool,
    /// Any parameter by its JSON name: --set key=value (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// `--set key=value` flags, each applied by `Params::set` (validation is the caller's).
pub fn apply_sets(p: &mut auger::Params, sets: &[String]) -> Result<()> {
    for kv in sets {
        let (k, v) = kv
            .split_once('=')
            .with_context(|| format!("invalid --set {kv:?}: expected key=value"))?;
        p.set(k.trim(), v.trim())?;
    }
    Ok(())
}

impl RodArgs {
    /// Phase two: the validated parameters.
    pub fn params(&self) -> Result<auger::Params> {
        let mut p = auger::Params::preset(&self.preset)?;
        if let Some(f) = self.hardness {
            p.set("hardness_f", &f.to_string())?;
        }
        if let Some(s) = &self.spacing {
            p.set("stabilizer_spacing_m", s)?;
        }
        if let Some(d) = self.duration {
            p.set("duration_s", &d.to_string())?;
        }
        if let Some(dt) = self.dt {
            p.set("dt_s", &dt.to_string())?;
        }
        apply_sets(&mut p, &self.set)?;
        p.validate()?;
        for (_, w) in auger::model::limits::check(&p, self.allow_coarse_dt, self.dt.is_some())? {
            eprintln!("warning: {w}");
        }
        Ok(p)
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Integrate one rod and write its time series, summary and plots.
    Simulate(simulate::SimulateArgs),
    /// Run a Monte Carlo sweep file (or one shard of it).
    Sweep(sweep::SweepArgs),
    /// Submit a sweep to Slurm: one job array of shards and a merge job after it.
    Slurm(slurm::SlurmArgs),
    /// Merge shard folders into the result of one run.
    Merge(sweep::MergeArgs),
    /// Find the widest stabilizer spacing whose exceedance probability is at most the target,
    /// per grid point, deciding each spacing tried sequentially at a stated confidence.
    OptimizeSpacing(optimize::OptimizeArgs),
    /// List the GPU adapters and backends wgpu sees, and which one `--backend auto` picks.
    Info(info::InfoArgs),
    /// Throughput of the backends on the same instances: a table (or JSON) with the GPU/CPU
    /// ratio measured in this run, FLOPs per instance-step and the fraction of the CPU's peak.
    Bench(bench::BenchArgs),
    /// Reproduce the paper: §3's cases and §4's field experiment, calibrated and predicted,
    /// written as report.md, report.json and SVG figures.
    Reproduce(reproduce::ReproduceArgs),
    /// Rerun the calibration alone (cutting-law scale, field constants) and write it as JSON.
    Calibrate(reproduce::CalibrateArgs),
    /// Drill holes with the drill-ahead field model for a list of stabilizer spacings and none,
    /// and say what depth each stabilizer buys (from a calibration JSON).
    DrillAhead(drill::DrillArgs),
    /// The time-step convergence study of a sweep file's rods: every observable's ensemble mean
    /// and 95th percentile at Δt, Δt/2, Δt/4, the observed order, the Richardson error at Δt,
    /// and which rods are chaotic (twins), as convergence.json and convergence.md.
    Convergence(convergence::ConvergenceArgs),
    /// Print the linear model's first natural frequencies (torsional, axial, lateral).
    Modes(simulate::ModesArgs),
    /// The BHA analysis: the rod at rest in a straight hole, its bit's side force and tilt, and
    /// where it first touches the wall (beam-column, on a fine mesh of its own).
    Statics(statics::StaticsArgs),
}

/// Phase two of `--backend`: the ready engine, with auto's fallback said in one line.
pub fn engine(backend: BackendChoice, threads: usize) -> Result<Engine> {
    Engine::select(backend, threads, &progress::Stderr).map_err(|e| match e {
        auger::Error::NoAdapter(why) => {
            anyhow::anyhow!("invalid --backend = gpu: no GPU adapter ({why})")
        }
        other => other.into(),
    })
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Slurm(a) => slurm::run(a),
        Command::Merge(a) => sweep::merge(a),
        Command::OptimizeSpacing(a) => optimize::run(a),
        Command::Info(a) => info::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Calibrate(a) => reproduce::calibrate(a),
        Command::DrillAhead(a) => drill::run(a),
        Command::Convergence(a) => convergence::run(a),
        Command::Modes(a) => simulate::modes(a),
        Command::Statics(a) => statics::run(a),
    }
}
