//! Subcommands: raw flags (clap) first, then validated library inputs, then the call.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};

mod bench;
mod info;
mod reproduce;
mod simulate;
mod slurm;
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
    /// Parameter preset: paper or steel.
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
        for kv in &self.set {
            let (k, v) = kv
                .split_once('=')
                .with_context(|| format!("invalid --set {kv:?}: expected key=value"))?;
            p.set(k.trim(), v.trim())?;
        }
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
    Simulate {
        #[command(flatten)]
        rod: RodArgs,
        /// Seed of the pick-load perturbations.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output folder.
        #[arg(long, default_value = "out/simulate")]
        out: PathBuf,
        /// Time-series sampling interval in s.
        #[arg(long, default_value_t = 0.005)]
        sample_interval: f64,
        /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
        #[arg(long, default_value = "auto")]
        backend: String,
    },
    /// Run a Monte Carlo sweep file (or one shard of it).
    Sweep {
        /// The sweep file (TOML: [sweep], [overrides], [grid], [random.*]; see sweeps/).
        file: PathBuf,
        /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
        #[arg(long, default_value = "auto")]
        backend: String,
        /// Instances per grid point (overrides the file).
        #[arg(long)]
        instances: Option<u32>,
        /// Worker threads (0: all cores).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Run the i-th of n slices: --shard i/n.
        #[arg(long)]
        shard: Option<String>,
        /// Output folder, owned by this run (earlier outputs in it are removed at start).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Refuse unless the file's fingerprint is this (what `auger slurm` submitted).
        #[arg(long, hide = true)]
        expect_fingerprint: Option<String>,
    },
    /// Submit a sweep to Slurm: one job array of shards and a merge job after it.
    Slurm(slurm::SlurmArgs),
    /// Merge shard folders into the result of one run.
    Merge {
        /// Shard folders, each holding one shard.json of the same sweep.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output folder for results.json, instances.csv and the plots.
        #[arg(long)]
        out: PathBuf,
    },
    /// List the GPU adapters and backends wgpu sees, and which one `--backend auto` picks.
    Info {
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Throughput of the backends on the same instances: a table (or JSON) with the GPU/CPU
    /// ratio measured in this run, FLOPs per instance-step and the fraction of the CPU's peak.
    Bench(bench::BenchArgs),
    /// Reproduce the paper: §3's cases and §4's field experiment, calibrated and predicted,
    /// written as report.md, report.json and SVG figures.
    Reproduce {
        /// Output folder for report.md, report.json and the figures.
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        #[command(flatten)]
        study: reproduce::StudyArgs,
    },
    /// Rerun the calibration alone (cutting-law scale, field constants) and write it as JSON.
    Calibrate {
        /// Output JSON file.
        #[arg(long, default_value = "out/calibration.json")]
        out: PathBuf,
        #[command(flatten)]
        study: reproduce::StudyArgs,
    },
    /// Print the linear model's first natural frequencies (torsional, axial, lateral).
    Modes {
        #[command(flatten)]
        rod: RodArgs,
        /// How many of each to print.
        #[arg(long, default_value_t = 5)]
        count: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

/// Phase two of `--backend`: the ready engine, with auto's fallback said in one line.
pub fn engine(backend: &str, threads: usize) -> Result<auger::backend::Engine> {
    use auger::backend::{BackendChoice, Engine};
    let choice = BackendChoice::parse(backend)?;
    Ok(Engine::select(choice, threads, &|note| {
        eprintln!("{note}")
    })?)
}

pub fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Simulate {
            rod,
            seed,
            out,
            sample_interval,
            backend,
        } => simulate::run(&rod.params()?, seed, &out, sample_interval, &backend),
        Command::Info { json } => info::run(json),
        Command::Reproduce { out, study } => reproduce::run(&out, &study),
        Command::Calibrate { out, study } => reproduce::calibrate(&out, &study),
        Command::Bench(args) => bench::run(args),
        Command::Modes { rod, count, json } => simulate::modes(&rod.params()?, count, json),
        Command::Sweep {
            file,
            backend,
            instances,
            threads,
            shard,
            out,
            expect_fingerprint,
        } => sweep::run(sweep::SweepArgs {
            file,
            backend,
            instances,
            threads,
            shard,
            out,
            expect_fingerprint,
        }),
        Command::Merge { dirs, out } => sweep::merge(&dirs, &out),
        Command::Slurm(args) => slurm::run(args),
    }
}
