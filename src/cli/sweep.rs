//! `auger sweep` and `auger merge`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Result};

use auger::backend::BackendChoice;
use auger::output::atomic;
use auger::output::outdir::OutDir;
use auger::report::results;
use auger::sweep::estimate;
use auger::sweep::stopping::{self, Stopping};
use auger::sweep::table::manifest::{Manifest, PART};
use auger::sweep::table::source::FileSource;
use auger::sweep::{self, stream, Shard, SweepPlan};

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
    let mut plan = sweep::load_for(&a.file, sweep::sections::Reader::Sweep)?;
    if let Some(expected) = a.expect_fingerprint.as_deref() {
        if plan.fingerprint != expected {
            bail!(
                "invalid sweep file {}: its fingerprint is {}, the submitted sweep's {expected} (edited after submission?); no shard was run",
                a.file.display(),
                plan.fingerprint
            );
        }
    }
    if let Some(n) = a.instances {
        let mut file = plan.file.clone();
        file.sweep.instances = n as i64;
        plan = SweepPlan::new(file)?;
    }
    if a.checkpoint_every == Some(0) {
        bail!("invalid --checkpoint-every = 0: expected at least 1 instance per chunk");
    }
    let stopping = Stopping::of(&plan.file, plan.base.measure_points_m.len())?;
    if stopping.is_some() && shard.count > 1 {
        bail!(
            "invalid --shard = {}/{}: a [stopping] sweep decides its size as it runs and cannot be cut into shards",
            shard.index,
            shard.count
        );
    }
    if stopping.is_some() && a.resume {
        bail!("invalid --resume: a [stopping] sweep holds its rounds in memory and cannot resume; run it again");
    }
    if a.check {
        return check(&plan, shard, stopping.as_ref(), &a);
    }
    let out = OutDir::claim(&a.out)?;
    let engine = super::engine(a.backend, a.threads)?;
    let started = std::time::Instant::now();
    let (plan, stop_report, mut warned) = match &stopping {
        Some(stop) => {
            let show = super::progress::Renderer::new(&a.progress);
            let (plan, report) = run_stopping(&plan, stop, &engine, &out, &show)?;
            show.finish();
            (plan, Some(report), show.warnings())
        }
        None => {
            let warned = run_fixed(&plan, shard, &engine, &out, &a)?;
            (plan, None, warned)
        }
    };
    let source = FileSource::open(&plan, &out.join(PART))?;
    let diverged = auger::sweep::results::diverged::diverged_report(&plan, &source)?;
    if let Some(report) = &diverged {
        if !plan.file.sweep.allow_diverged {
            if a.csv {
                results::write_instances_csv(&out.join("instances.csv"), &source)?;
            }
            bail!(
                "{report}; instances.parquet marks them (diverged_at_s) and no results.json was written; set [sweep] allow_diverged = true to count them as exceeding and leave them out of the statistics"
            );
        }
        eprintln!("warning: {report}; allowed: left out of the statistics, counted as exceeding");
        warned.push(format!(
            "{report}; allowed: left out of the statistics, counted as exceeding"
        ));
    }
    drop(source);
    if shard.count == 1 {
        if let Some(report) = &stop_report {
            atomic::write_json(&out.join("stopping.json"), report)?;
            let _ = std::fs::remove_file(out.join("round.json"));
        }
        let info = auger::report::pages::RunInfo {
            input_name: a.file.display().to_string(),
            input_text: std::fs::read_to_string(&a.file).unwrap_or_default(),
            backend: format!("{} ({})", engine.kind(), engine.device()),
            wall_s: Some(started.elapsed().as_secs_f64()),
            stopped: stop_report.as_ref().and_then(|r| {
                r.rounds.last().map(|last| {
                    format!(
                        "The [stopping] sweep stopped by {} after {} rounds at {last}.",
                        r.stopped_by,
                        r.rounds.len()
                    )
                })
            }),
            warnings: warned,
        };
        let done = results::write_complete(&out.path, &plan, a.csv, &info)?;
        stream::remove_checkpoint(&out.path)?;
        print_summary(&plan, &done, &out.path);
        if let Some(report) = &stop_report {
            let last = report.rounds.last().expect("a round");
            println!(
                "stopped by {} after {} rounds at {last} (see stopping.json)",
                report.stopped_by,
                report.rounds.len()
            );
        }
    } else {
        if a.csv {
            let source = FileSource::open(&plan, &out.join(PART))?;
            results::write_instances_csv(&out.join("instances.csv"), &source)?;
        }
        stream::remove_checkpoint(&out.path)?;
        println!(
            "shard {}/{} written to {}; merge all shards with `auger merge`",
            shard.index,
            shard.count,
            a.out.display()
        );
    }
    Ok(())
}

/// `--check`: the validated plan, every instance of this shard drawn and checked, and the
/// run's estimate, printed (JSON with `--json`) without running or touching the output folder.
fn check(plan: &SweepPlan, shard: Shard, stopping: Option<&Stopping>, a: &SweepArgs) -> Result<()> {
    let range = shard.range(plan.total_instances());
    let warnings = auger::sweep::run::check_range(plan, range.clone())?;
    // The CPU's estimate: a check does not start a GPU.
    let engine = auger::backend::Engine::cpu(a.threads);
    let count = (range.end - range.start) as u64;
    let estimate = match stopping {
        Some(stop) => {
            let capped = SweepPlan::new(stopping::resized(&plan.file, stop.max_instances))?;
            estimate::of_sweep(&capped, capped.total_instances() as u64, &engine)
        }
        None => {
            let chunk = a
                .checkpoint_every
                .unwrap_or_else(|| stream::default_chunk(&engine));
            let probe = a
                .out
                .ancestors()
                .find(|d| d.is_dir())
                .unwrap_or(Path::new("."));
            estimate::of_streamed(plan, count, chunk as u64, &engine, probe, a.csv)
        }
    };
    estimate.check()?;
    let groups: Vec<serde_json::Value> = plan
        .groups
        .iter()
        .map(|g| {
            serde_json::json!({
                "label": g.label(),
                "values": g.values.iter().map(|(k, v)| (k.clone(), *v)).collect::<std::collections::BTreeMap<_, _>>(),
            })
        })
        .collect();
    let report = serde_json::json!({
        "ok": true,
        "file": a.file.display().to_string(),
        "fingerprint": plan.fingerprint,
        "seed": plan.seed,
        "instances_per_group": plan.instances_per_group,
        "total_instances": plan.total_instances(),
        "shard": {"index": shard.index, "count": shard.count, "instances": count},
        "random": plan.random.iter().map(|(n, d)| serde_json::json!({"name": n, "distribution": d.to_string()})).collect::<Vec<_>>(),
        "groups": groups,
        "sensitivity": plan.sensitivity.is_some(),
        "stopping": stopping.is_some(),
        "estimate": {
            "instances": estimate.instances,
            "instance_steps": estimate.instance_steps,
            "memory_bytes": estimate.bytes,
            "available_memory_bytes": estimate.available_bytes,
            "cpu_seconds": estimate.seconds,
            "disk_bytes": estimate.disk.map(|d| d.0),
            "disk_free_bytes": estimate.disk.and_then(|d| d.1),
        },
        "warnings": warnings,
    });
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).expect("a plan as JSON")
        );
    } else {
        for w in &warnings {
            eprintln!("warning: {w}");
        }
        println!(
            "{}: valid, fingerprint {}; {} grid points × {} instances = {} in all ({} in this shard)",
            a.file.display(),
            plan.fingerprint,
            plan.groups.len(),
            plan.instances_per_group,
            plan.total_instances(),
            count
        );
        println!("{estimate}");
    }
    Ok(())
}

/// A `[stopping]` sweep: rounds in memory (its cap was checked against this machine's memory),
/// then its table written whole.
fn run_stopping(
    plan: &SweepPlan,
    stop: &Stopping,
    engine: &auger::backend::Engine,
    out: &OutDir,
    show: &super::progress::Renderer,
) -> Result<(SweepPlan, stopping::StoppingReport)> {
    // Memory for the cap, before anything runs.
    let groups = plan.groups.len() as u64;
    if groups * stop.max_instances as u64 > u32::MAX as u64 {
        bail!(
            "invalid stopping.max_instances = {}: that many rods for each of {groups} grid points is more than 2^32 instances in all",
            stop.max_instances
        );
    }
    let capped = SweepPlan::new(stopping::resized(&plan.file, stop.max_instances))?;
    let estimate = estimate::of_sweep(&capped, capped.total_instances() as u64, engine);
    if let Some((need, have)) = estimate.shortfall() {
        bail!(
            "invalid stopping.max_instances = {}: at the cap the sweep needs about {need:.1} GB of memory, this machine has {have:.1} GB available; lower the cap",
            stop.max_instances
        );
    }
    // The first round's rods checked as a fixed sweep's are, their warnings said once.
    for w in auger::sweep::run::check_range(plan, 0..plan.total_instances())? {
        show.warn(&w);
    }
    let start = std::time::Instant::now();
    let (plan, records, report) =
        stopping::run(&plan.file, stop, engine, &mut |plan, records, report| {
            let r = report.rounds.last().expect("a round");
            show.say(&format!("round {}: {r}: running on", report.rounds.len()));
            let cap = plan.groups.len() as u64 * stop.max_instances as u64;
            show.tick(&auger::progress::Tick {
                stage: "stopping (rods at most the cap)",
                done: records.len() as u64,
                total: cap.max(records.len() as u64),
                diverged: records.iter().filter(|r| r.observables.diverged()).count() as u64,
                chunk: None,
            });
            // The last complete round, labelled as partial: not results.json.
            let partial = serde_json::json!({
                "final": false,
                "stopping": report,
                "results": auger::sweep::results::ensemble::analyse(plan, records),
            });
            atomic::write_json(&out.join("round.json"), &partial)
        })?;
    let wall = start.elapsed().as_secs_f64();
    report_speed(&plan, records.len() as u64, wall, engine);
    results::write_table(&out.path, &plan, &records)?;
    Manifest::write(&plan, Shard { index: 0, count: 1 }, &out.path)?;
    Ok((plan, report))
}

fn report_speed(plan: &SweepPlan, count: u64, wall: f64, engine: &auger::backend::Engine) {
    // A resumed run whose chunks were all done ran nothing: no speed to give.
    if count == 0 {
        return;
    }
    let steps = plan.base.steps() as f64 * count as f64;
    eprintln!(
        "ran {count} instances ({} steps each) in {wall:.2} s: {:.3e} instance-steps/s on the {} backend ({})",
        plan.base.steps(),
        steps / wall,
        engine.kind(),
        engine.device()
    );
}

/// A fixed-size sweep (or shard): the estimate, then the streamed run with progress, its
/// table and manifest in `out`.
fn run_fixed(
    plan: &SweepPlan,
    shard: Shard,
    engine: &auger::backend::Engine,
    out: &OutDir,
    a: &SweepArgs,
) -> Result<Vec<String>> {
    let range = shard.range(plan.total_instances());
    let count = (range.end - range.start) as u64;
    let chunk = a
        .checkpoint_every
        .unwrap_or_else(|| stream::default_chunk(engine));
    // Memory first: it is refused before the instances are drawn and checked.
    let estimate = estimate::of_streamed(plan, count, chunk as u64, engine, &out.path, a.csv);
    estimate.check()?;
    if estimate.worth_printing() {
        eprintln!("{estimate}");
    }
    let show = super::progress::Renderer::new(&a.progress);
    let opts = stream::Options {
        shard,
        resume: a.resume,
        chunk,
    };
    let warn = |w: &str| show.warn(w);
    let done = stream::run(plan, engine, &out.path, &opts, &warn, &|t| show.tick(t))?;
    show.finish();
    if done.resumed > 0 {
        eprintln!(
            "resumed: {} of {count} instances were done in {}",
            done.resumed,
            out.join(stream::CHECKPOINT).display()
        );
    }
    report_speed(plan, done.ran, done.wall_s, engine);
    Manifest::write(plan, shard, &out.path)?;
    Ok(show.warnings())
}

pub fn merge(a: MergeArgs) -> Result<()> {
    // Claiming a shard's own folder would remove the table being merged.
    let same = |d: &Path| match (d.canonicalize(), a.out.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if let Some(d) = a.dirs.iter().find(|d| same(d)) {
        bail!(
            "invalid --out = {}: it is the shard folder {} being merged; choose another folder",
            a.out.display(),
            d.display()
        );
    }
    let out = OutDir::claim(&a.out)?;
    let plan = auger::sweep::table::merge::merge_shards(&a.dirs, &out.path)?;
    Manifest::write(&plan, Shard { index: 0, count: 1 }, &out.path)?;
    let source = FileSource::open(&plan, &out.join(PART))?;
    let mut warned = vec![];
    if let Some(report) = auger::sweep::results::diverged::diverged_report(&plan, &source)? {
        if !plan.file.sweep.allow_diverged {
            bail!("{report}; no results.json was written; set [sweep] allow_diverged = true to accept them");
        }
        eprintln!("warning: {report}; allowed: left out of the statistics, counted as exceeding");
        warned.push(format!(
            "{report}; allowed: left out of the statistics, counted as exceeding"
        ));
    }
    drop(source);
    let info = auger::report::pages::RunInfo {
        input_name: "the merged sweep (its canonical form)".into(),
        input_text: toml::to_string(&plan.file).unwrap_or_default(),
        backend: format!("merged from {} shard folders", a.dirs.len()),
        wall_s: None,
        stopped: None,
        warnings: warned,
    };
    let done = results::write_complete(&out.path, &plan, a.csv, &info)?;
    print_summary(&plan, &done, &out.path);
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
        let grid: Vec<String> = s.grid.iter().map(|(k, v)| format!("{k} = {v}")).collect();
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
}

/// Per grid point and output, the factors by total index, rounded, with their intervals.
fn print_sensitivity(sens: &serde_json::Value, out: &Path) {
    println!(
        "Sobol' indices (N = {}, {} runs per grid point, {:.0} % bootstrap intervals; all in {}):",
        sens["N"],
        sens["runs"],
        100.0 * sens["confidence"].as_f64().unwrap_or(0.95),
        out.join("sensitivity.json").display()
    );
    for gp in sens["grid_points"].as_array().into_iter().flatten() {
        let label = gp["label"].as_str().unwrap_or("");
        for o in gp["outputs"].as_array().into_iter().flatten() {
            let name = o["output"].as_str().unwrap_or("?");
            let head = if label.is_empty() {
                format!("  {name}")
            } else {
                format!("  {name} ({label})")
            };
            if let Some(e) = o["error"].as_str() {
                println!("{head}: {e}");
                continue;
            }
            let mut f: Vec<&serde_json::Value> =
                o["factors"].as_array().into_iter().flatten().collect();
            f.sort_by(|a, b| {
                let st = |v: &serde_json::Value| v["ST"].as_f64().unwrap_or(f64::NAN);
                st(b).total_cmp(&st(a))
            });
            let text: Vec<String> = f
                .iter()
                .map(|x| {
                    let v = |k: &str| x[k].as_f64().unwrap_or(f64::NAN);
                    format!(
                        "{} ST {:.2} [{:.2}, {:.2}] S1 {:.2}",
                        x["factor"].as_str().unwrap_or("?"),
                        v("ST"),
                        x["ST_ci"][0].as_f64().unwrap_or(f64::NAN),
                        x["ST_ci"][1].as_f64().unwrap_or(f64::NAN),
                        v("S1")
                    )
                })
                .collect();
            println!("{head}: {}", text.join("; "));
        }
    }
}
