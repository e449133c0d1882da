//! `auger sweep` and `auger merge`.

use std::path::{Path, PathBuf};

use anyhow::Result;

use auger::backend::BackendChoice;
use auger::report::results;
use auger::studies::sweep::{Outcome, RunOptions, Sweep};
use auger::sweep::results::sensitivity::{OutputEntry, SensitivityResults};
use auger::sweep::{Shard, SweepPlan};

#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (TOML: [sweep], [overrides], [grid], [random.*]; see sweeps/).
    pub file: PathBuf,
    /// Backend: auto (a hardware GPU if present, else the CPU), cpu or gpu.
    #[arg(long, default_value = "auto")]
    pub backend: BackendChoice,
    /// Instances per grid point (overrides the file).
    #[arg(long)]
    pub instances: Option<u32>,
    /// Worker threads (0: all cores).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Run the i-th of n slices: --shard i/n.
    #[arg(long)]
    pub shard: Option<String>,
    /// Output folder, owned by this run (earlier outputs in it are removed at start).
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// Continue a run killed or preempted in OUT from its last finished chunk (its
    /// checkpoint); the outputs equal an uninterrupted run's. Without a checkpoint it starts.
    #[arg(long)]
    pub resume: bool,
    /// Also write instances.csv (the table is always written as instances.parquet).
    #[arg(long)]
    pub csv: bool,
    /// Instances per checkpointed chunk [default: 16384 on the CPU, 131072 on a GPU].
    #[arg(long)]
    pub checkpoint_every: Option<u32>,
    #[command(flatten)]
    pub progress: super::progress::ProgressArgs,
    /// Validate and estimate only: run nothing, leave --out alone.
    #[arg(long)]
    pub check: bool,
    /// With --check: print the plan as JSON on stdout.
    #[arg(long, requires = "check")]
    pub json: bool,
    /// Refuse unless the file's fingerprint is this (what `auger slurm` submitted).
    #[arg(long, hide = true)]
    pub expect_fingerprint: Option<String>,
}

#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Shard folders, each holding the manifest.json and instances.parquet of one shard of
    /// the same sweep.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output folder for results.json, instances.parquet and the plots.
    #[arg(long)]
    pub out: PathBuf,
    /// Also write instances.csv.
    #[arg(long)]
    pub csv: bool,
}

pub fn run(a: SweepArgs) -> Result<()> {
    let shard = a
        .shard
        .as_deref()
        .map(|text| {
            Shard::parse(text).map_err(|_| {
                anyhow::anyhow!("invalid --shard = {text}: expected i/n with 0 <= i < n")
            })
        })
        .transpose()?
        .unwrap_or(Shard { index: 0, count: 1 });
    let mut sweep = Sweep::from_file(&a.file)?;
    if let Some(expected) = a.expect_fingerprint.as_deref() {
        sweep.expect_fingerprint(expected)?;
    }
    if let Some(n) = a.instances {
        sweep = sweep.with_instances(n)?;
    }
    let opts = RunOptions {
        shard,
        resume: a.resume,
        csv: a.csv,
        checkpoint_every: a.checkpoint_every,
    };
    if a.check {
        return check(&sweep, &opts, &a);
    }
    // Refused before a GPU is started for it.
    sweep.validate(&opts)?;
    let engine = super::engine(a.backend, a.threads)?;
    let show = super::progress::Renderer::new(&a.progress);
    let outcome = sweep.run(&engine, &a.out, &opts, &show);
    show.finish();
    match outcome? {
        Outcome::Shard { shard } => println!(
            "shard {}/{} written to {}; merge all shards with `auger merge`",
            shard.index,
            shard.count,
            a.out.display()
        ),
        outcome @ Outcome::Complete { .. } => {
            let Outcome::Complete { complete, stopping } = &outcome else {
                unreachable!()
            };
            print_summary(outcome.plan(&sweep), complete, &a.out);
            if let Some(s) = stopping {
                let last = s.report.rounds.last().expect("a round");
                println!(
                    "stopped by {} after {} rounds at {last} (see stopping.json)",
                    s.report.stopped_by,
                    s.report.rounds.len()
                );
            }
        }
    }
    Ok(())
}

/// `--check`: the validated plan, every instance of this shard drawn and checked, and the
/// run's estimate, printed (JSON with `--json`) without running or touching the output folder.
fn check(sweep: &Sweep, opts: &RunOptions, a: &SweepArgs) -> Result<()> {
    let check = sweep.check(opts, a.threads, &a.out)?;
    let plan = sweep.plan();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&check.plan).expect("a plan as JSON")
        );
    } else {
        for w in &check.plan.warnings {
            eprintln!("warning: {w}");
        }
        println!(
            "{}: valid, fingerprint {}; {} grid points × {} instances = {} in all ({} in this shard)",
            a.file.display(),
            plan.fingerprint,
            plan.groups.len(),
            plan.instances_per_group,
            plan.total_instances(),
            check.plan.shard.instances
        );
        println!("{}", check.estimate);
    }
    Ok(())
}

pub fn merge(a: MergeArgs) -> Result<()> {
    let show = super::progress::Stderr;
    let (plan, done) = auger::studies::sweep::merge(&a.dirs, &a.out, a.csv, &show)?;
    print_summary(&plan, &done, &a.out);
    Ok(())
}

/// The console's summary: one labelled, rounded row per group (every grid axis in its label)
/// and one line per spacing study.
fn print_summary(plan: &SweepPlan, done: &results::Complete, out: &Path) {
    let res = &done.results;
    println!("wrote {}", out.join("results.json").display());
    let points: Vec<String> = plan
        .base
        .measure_points_m
        .iter()
        .map(|y| format!("{y} m"))
        .collect();
    println!(
        "mean max radius (mm) at {}; b: ensemble fit exponent (1/m)",
        points.join(", ")
    );
    for (g, (group, r)) in plan.groups.iter().zip(&res.groups).enumerate() {
        let mean: Vec<String> = r
            .max_radius_mm
            .mean
            .iter()
            .map(|x| {
                if x.is_finite() {
                    format!("{x:.1}")
                } else {
                    "n/a".into()
                }
            })
            .collect();
        let b = r
            .fit
            .as_ref()
            .map_or("n/a".into(), |f| format!("{:.4}", f.b_per_m));
        println!(
            "  group {g} ({}): n = {}{}  radius {}  b = {b}",
            group.label(),
            r.instances,
            if r.diverged > 0 {
                format!(" ({} diverged)", r.diverged)
            } else {
                String::new()
            },
            mean.join(" / ")
        );
    }
    for s in &res.spacing_study {
        let spacings: Vec<String> = s
            .spacings_m
            .iter()
            .map(|v| v.as_f64().map_or("none".into(), |x| format!("{x} m")))
            .collect();
        let probs: Vec<String> = s
            .exceedance_probability
            .iter()
            .map(|p| format!("{p:.2}"))
            .collect();
        let grid = s.grid_text();
        println!(
            "  spacing study ({}): P(radius > {:?} mm) at {} = {} -> recommended: {} (jump rule: {})",
            if grid.is_empty() {
                "all".into()
            } else {
                grid.join(", ")
            },
            s.radius_limit_mm,
            spacings.join(", "),
            probs.join(", "),
            s.recommendation,
            s.jump_rule_spacing_m
                .map_or("no jump".into(), |x| format!("{x} m"))
        );
    }
    if let Some(sens) = &done.sensitivity {
        print_sensitivity(sens, out);
    }
    for w in &res.warnings {
        eprintln!("warning: {w}");
    }
}

/// Per grid point and output, the factors by total index, rounded, with their intervals.
fn print_sensitivity(sens: &SensitivityResults, out: &Path) {
    println!(
        "Sobol' indices (N = {}, {} runs per grid point, {:.0} % bootstrap intervals; all in {}):",
        sens.base_rows,
        sens.runs,
        100.0 * sens.confidence,
        out.join("sensitivity.json").display()
    );
    for gp in &sens.grid_points {
        for o in &gp.outputs {
            let head = if gp.label.is_empty() {
                format!("  {}", o.output())
            } else {
                format!("  {} ({})", o.output(), gp.label)
            };
            let o = match o {
                OutputEntry::Refused { error, .. } => {
                    println!("{head}: {error}");
                    continue;
                }
                OutputEntry::Indices(o) => o,
            };
            let mut f: Vec<_> = o.factors.iter().collect();
            f.sort_by(|a, b| b.st.total_cmp(&a.st));
            let text: Vec<String> = f
                .iter()
                .map(|x| {
                    format!(
                        "{} ST {:.2} [{:.2}, {:.2}] S1 {:.2}",
                        x.factor, x.st, x.st_ci[0], x.st_ci[1], x.s1
                    )
                })
                .collect();
            println!("{head}: {}", text.join("; "));
        }
    }
}
