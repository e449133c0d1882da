//! A sweep file run end to end, with every rule a sweep is held to: the shard and size checks,
//! the memory and disk estimate, the streamed (resumable) or `[stopping]` run, the divergence
//! refusal, and the complete outputs with `results.json` last. The CLI parses flags, calls
//! this and prints; a host program does the same through the same rules.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

use serde::Serialize;

use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::output::atomic;
use crate::output::outdir::OutDir;
use crate::progress::{Observer, Tick};
use crate::report::pages::RunInfo;
use crate::report::results::{self, Complete};
use crate::sweep::estimate::{self, Estimate};
use crate::sweep::results::diverged::diverged_report;
use crate::sweep::stopping::{self, Stopping, StoppingReport};
use crate::sweep::table::manifest::{Manifest, PART};
use crate::sweep::table::source::FileSource;
use crate::sweep::{self, sections, stream, Shard, SweepPlan};

/// A validated sweep file, ready to check or run.
pub struct Sweep {
    plan: SweepPlan,
    stopping: Option<Stopping>,
    /// Where the file came from and its text, as the report shows them.
    input_name: String,
    input_text: String,
}

/// How a run is cut and kept.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The slice of the sweep this run does (0/1: all of it).
    pub shard: Shard,
    /// Continue from the checkpoint a killed or cancelled run left in the output folder.
    pub resume: bool,
    /// Also write `instances.csv`.
    pub csv: bool,
    /// Instances per checkpointed chunk (None: the engine's default).
    pub checkpoint_every: Option<u32>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            shard: Shard { index: 0, count: 1 },
            resume: false,
            csv: false,
            checkpoint_every: None,
        }
    }
}

impl RunOptions {
    /// These options with `n` instances per checkpointed chunk.
    pub fn checkpoint_every(self, n: u32) -> Self {
        RunOptions {
            checkpoint_every: Some(n),
            ..self
        }
    }
    /// These options, continuing from the output folder's checkpoint.
    pub fn resumed(self) -> Self {
        RunOptions {
            resume: true,
            ..self
        }
    }
}

/// What a finished run left in its folder.
pub enum Outcome {
    /// The whole sweep: `results.json` and everything beside it.
    Complete {
        complete: Box<Complete>,
        /// A `[stopping]` sweep's size when it stopped and its rounds (`stopping.json`).
        stopping: Option<Box<Stopped>>,
    },
    /// One shard of several: its table and manifest, for `merge`.
    Shard { shard: Shard },
}

/// Where a `[stopping]` sweep stopped.
pub struct Stopped {
    /// The sweep at the size it stopped at.
    pub plan: SweepPlan,
    pub report: StoppingReport,
}

impl Outcome {
    /// The sweep as it ran: a `[stopping]` sweep at the size it stopped at.
    pub fn plan<'a>(&'a self, sweep: &'a Sweep) -> &'a SweepPlan {
        match self {
            Outcome::Complete {
                stopping: Some(s), ..
            } => &s.plan,
            _ => sweep.plan(),
        }
    }
}

/// A warning said to the observer and kept for the run's report.
struct Collecting<'a> {
    inner: &'a dyn Observer,
    warnings: Mutex<Vec<String>>,
}

impl Observer for Collecting<'_> {
    fn tick(&self, t: &Tick) {
        self.inner.tick(t)
    }
    fn say(&self, line: &str) {
        self.inner.say(line)
    }
    fn warn(&self, line: &str) {
        self.inner.warn(line);
        self.warnings
            .lock()
            .expect("warnings")
            .push(line.to_string());
    }
    fn cancelled(&self) -> bool {
        self.inner.cancelled()
    }
}

impl<'a> Collecting<'a> {
    fn new(inner: &'a dyn Observer) -> Self {
        Collecting {
            inner,
            warnings: Mutex::new(vec![]),
        }
    }
    fn warnings(&self) -> Vec<String> {
        self.warnings.lock().expect("warnings").clone()
    }
}

impl Sweep {
    /// Reads and validates a sweep file, refusing sections `sweep` does not run.
    pub fn from_file(path: &Path) -> Result<Sweep> {
        let plan = sweep::load_for(path, sections::Reader::Sweep)?;
        let input_text = std::fs::read_to_string(path).unwrap_or_default();
        Sweep::of_plan(plan, path.display().to_string(), input_text)
    }

    /// A sweep file's text, named `name` in errors and the report.
    pub fn from_toml(text: &str, name: &str) -> Result<Sweep> {
        let file = sweep::schema::parse(text, name)?;
        sections::check(&file, sections::Reader::Sweep)?;
        Sweep::of_plan(SweepPlan::new(file)?, name.to_string(), text.to_string())
    }

    fn of_plan(plan: SweepPlan, input_name: String, input_text: String) -> Result<Sweep> {
        let stopping = Stopping::of(&plan.file, plan.base.measure_points_m.len())?;
        Ok(Sweep {
            plan,
            stopping,
            input_name,
            input_text,
        })
    }

    /// The same sweep with `n` instances per grid point.
    pub fn with_instances(self, n: u32) -> Result<Sweep> {
        let mut file = self.plan.file.clone();
        file.sweep.instances = n as i64;
        Sweep::of_plan(SweepPlan::new(file)?, self.input_name, self.input_text)
    }

    /// Refuses unless the file's fingerprint is `expected` (what a cluster submission ran).
    pub fn expect_fingerprint(&self, expected: &str) -> Result<()> {
        if self.plan.fingerprint == expected {
            return Ok(());
        }
        Err(Error::Refused(format!(
            "invalid sweep file {}: its fingerprint is {}, the submitted sweep's {expected} (edited after submission?); no shard was run",
            self.input_name, self.plan.fingerprint
        )))
    }

    pub fn plan(&self) -> &SweepPlan {
        &self.plan
    }

    /// Refuses options this sweep cannot run with (a `[stopping]` sweep cut into shards or
    /// resumed, a chunk of 0): `check` and `run` call it first; a caller that starts a GPU
    /// first calls it before that.
    pub fn validate(&self, opts: &RunOptions) -> Result<()> {
        if opts.checkpoint_every == Some(0) {
            return Err(Error::invalid(
                "--checkpoint-every",
                0,
                "expected at least 1 instance per chunk",
            ));
        }
        if self.stopping.is_some() && opts.shard.count > 1 {
            return Err(Error::invalid(
                "--shard",
                format!("{}/{}", opts.shard.index, opts.shard.count),
                "a [stopping] sweep decides its size as it runs and cannot be cut into shards",
            ));
        }
        if self.stopping.is_some() && opts.resume {
            return Err(Error::Refused(
                "invalid --resume: a [stopping] sweep holds its rounds in memory and cannot resume; run it again".into(),
            ));
        }
        Ok(())
    }

    /// Validates everything a run would, draws and checks every instance of the shard, and
    /// estimates it on the CPU (a check starts no GPU), without running or touching `out`.
    pub fn check(&self, opts: &RunOptions, threads: usize, out: &Path) -> Result<Check> {
        self.validate(opts)?;
        let plan = &self.plan;
        let range = opts.shard.range(plan.total_instances());
        let warnings = sweep::run::check_range(plan, range.clone())?;
        let engine = Engine::cpu(threads);
        let count = (range.end - range.start) as u64;
        let estimate = match &self.stopping {
            Some(stop) => {
                let capped = at_cap(plan, stop)?;
                estimate::of_sweep(&capped, capped.total_instances() as u64, &engine)
            }
            None => {
                let chunk = opts
                    .checkpoint_every
                    .unwrap_or_else(|| engine.default_chunk());
                let probe = out
                    .ancestors()
                    .find(|d| d.is_dir())
                    .unwrap_or(Path::new("."));
                estimate::of_streamed(plan, count, chunk as u64, &engine, probe, opts.csv)
            }
        };
        estimate.check()?;
        Ok(Check {
            plan: CheckedPlan::of(self, opts.shard, count, &estimate, warnings),
            estimate,
        })
    }

    /// Runs the sweep (or its shard) on `engine` into `out`, which the run owns (earlier
    /// outputs in it are removed first, unless resuming). `observer` sees the progress and
    /// may cancel between batches: a cancelled streamed run leaves its checkpoint, and no
    /// completion marker.
    pub fn run(
        &self,
        engine: &Engine,
        out: &Path,
        opts: &RunOptions,
        observer: &dyn Observer,
    ) -> Result<Outcome> {
        self.validate(opts)?;
        let out = OutDir::claim(out)?;
        let observer = Collecting::new(observer);
        let started = std::time::Instant::now();
        let stopped = match &self.stopping {
            Some(stop) => {
                let (plan, report) = run_stopping(&self.plan, stop, engine, &out, &observer)?;
                Some(Box::new(Stopped { plan, report }))
            }
            None => {
                run_fixed(&self.plan, opts, engine, &out, &observer)?;
                None
            }
        };
        let plan = stopped.as_ref().map_or(&self.plan, |s| &s.plan);
        let stop_report = stopped.as_ref().map(|s| &s.report);
        let source = FileSource::open(plan, &out.join(PART))?;
        if let Some(report) = refused_divergence(plan, &source, &observer)? {
            if opts.csv {
                results::write_instances_csv(&out.join("instances.csv"), &source)?;
            }
            return Err(Error::Refused(format!("{report}; instances.parquet marks them (diverged_at_s) and no results.json was written; set [sweep] allow_diverged = true to count them as exceeding and leave them out of the statistics")));
        }
        drop(source);
        if opts.shard.count > 1 {
            if opts.csv {
                let source = FileSource::open(plan, &out.join(PART))?;
                results::write_instances_csv(&out.join("instances.csv"), &source)?;
            }
            stream::remove_checkpoint(&out.path)?;
            return Ok(Outcome::Shard { shard: opts.shard });
        }
        if let Some(report) = stop_report {
            atomic::write_json(&out.join("stopping.json"), report)?;
            let _ = std::fs::remove_file(out.join("round.json"));
        }
        let info = RunInfo {
            input_name: self.input_name.clone(),
            input_text: self.input_text.clone(),
            backend: format!("{} ({})", engine.kind(), engine.device()),
            wall_s: Some(started.elapsed().as_secs_f64()),
            stopped: stop_report.and_then(|r| {
                r.rounds.last().map(|last| {
                    format!(
                        "The [stopping] sweep stopped by {} after {} rounds at {last}.",
                        r.stopped_by,
                        r.rounds.len()
                    )
                })
            }),
            warnings: observer.warnings(),
        };
        let complete = results::write_complete(&out.path, plan, opts.csv, &info)?;
        stream::remove_checkpoint(&out.path)?;
        Ok(Outcome::Complete {
            complete: Box::new(complete),
            stopping: stopped,
        })
    }
}

/// The divergence rule every sweep's table is held to: the account of its diverged rods where
/// they refuse the run, None where there are none or `[sweep] allow_diverged` accepts them (then
/// said as a warning).
fn refused_divergence(
    plan: &SweepPlan,
    source: &FileSource,
    observer: &dyn Observer,
) -> Result<Option<String>> {
    let Some(report) = diverged_report(plan, source)? else {
        return Ok(None);
    };
    if !plan.file.sweep.allow_diverged {
        return Ok(Some(report));
    }
    observer.warn(&format!(
        "{report}; allowed: left out of the statistics, counted as exceeding"
    ));
    Ok(None)
}

/// A `[stopping]` sweep at its cap: what its memory is checked against before it starts.
fn at_cap(plan: &SweepPlan, stop: &Stopping) -> Result<SweepPlan> {
    SweepPlan::new(stopping::resized(&plan.file, stop.max_instances))
}

/// A fixed-size sweep (or shard): the estimate, then the streamed run, its table and manifest
/// in `out`.
fn run_fixed(
    plan: &SweepPlan,
    opts: &RunOptions,
    engine: &Engine,
    out: &OutDir,
    observer: &dyn Observer,
) -> Result<()> {
    let range = opts.shard.range(plan.total_instances());
    let count = (range.end - range.start) as u64;
    let chunk = opts
        .checkpoint_every
        .unwrap_or_else(|| engine.default_chunk());
    // Memory first: it is refused before the instances are drawn and checked.
    let estimate = estimate::of_streamed(plan, count, chunk as u64, engine, &out.path, opts.csv);
    estimate.check()?;
    if estimate.worth_printing() {
        observer.say(&estimate.to_string());
    }
    let stream_opts = stream::Options {
        shard: opts.shard,
        resume: opts.resume,
        chunk,
    };
    let done = stream::run(plan, engine, &out.path, &stream_opts, observer)?;
    if done.resumed > 0 {
        observer.say(&format!(
            "resumed: {} of {count} instances were done in {}",
            done.resumed,
            out.join(stream::CHECKPOINT).display()
        ));
    }
    say_speed(plan, done.ran, done.wall_s, engine, observer);
    Manifest::write(plan, opts.shard, &out.path)
}

/// A `[stopping]` sweep: rounds in memory (its cap checked against this machine's memory),
/// each complete round's partial results in `round.json`, then its table written whole.
fn run_stopping(
    plan: &SweepPlan,
    stop: &Stopping,
    engine: &Engine,
    out: &OutDir,
    observer: &dyn Observer,
) -> Result<(SweepPlan, StoppingReport)> {
    let groups = plan.groups.len() as u64;
    if groups * stop.max_instances as u64 > u32::MAX as u64 {
        return Err(Error::invalid(
            "stopping.max_instances",
            stop.max_instances,
            &format!("that many rods for each of {groups} grid points is more than 2^32 instances in all"),
        ));
    }
    let capped = at_cap(plan, stop)?;
    let estimate = estimate::of_sweep(&capped, capped.total_instances() as u64, engine);
    if let Some((need, have)) = estimate.shortfall() {
        return Err(Error::invalid(
            "stopping.max_instances",
            stop.max_instances,
            &format!("at the cap the sweep needs about {need:.1} GB of memory, this machine has {have:.1} GB available; lower the cap"),
        ));
    }
    // The first round's rods checked as a fixed sweep's are, their warnings said once.
    for w in sweep::run::check_range(plan, 0..plan.total_instances())? {
        observer.warn(&w);
    }
    let start = std::time::Instant::now();
    let (plan, records, report) = stopping::run(
        &plan.file,
        stop,
        engine,
        observer,
        &mut |plan, records, report| {
            let r = report.rounds.last().expect("a round");
            observer.say(&format!("round {}: {r}: running on", report.rounds.len()));
            let cap = plan.groups.len() as u64 * stop.max_instances as u64;
            observer.tick(&Tick {
                stage: "stopping (rods at most the cap)",
                done: records.len() as u64,
                total: cap.max(records.len() as u64),
                diverged: records.iter().filter(|r| r.observables.diverged()).count() as u64,
                chunk: None,
            });
            // The last complete round, labelled as partial: not results.json.
            let partial = stopping::PartialRound {
                r#final: false,
                stopping: report,
                results: &crate::sweep::results::ensemble::analyse(plan, records),
            };
            atomic::write_json(&out.join("round.json"), &partial)
        },
    )?;
    let wall = start.elapsed().as_secs_f64();
    say_speed(&plan, records.len() as u64, wall, engine, observer);
    results::write_table(&out.path, &plan, &records)?;
    Manifest::write(&plan, Shard { index: 0, count: 1 }, &out.path)?;
    Ok((plan, report))
}

fn say_speed(plan: &SweepPlan, count: u64, wall: f64, engine: &Engine, observer: &dyn Observer) {
    // A resumed run whose chunks were all done ran nothing: no speed to give.
    if count == 0 {
        return;
    }
    let steps = plan.base.steps() as f64 * count as f64;
    observer.say(&format!(
        "ran {count} instances ({} steps each) in {wall:.2} s: {:.3e} instance-steps/s on the {} backend ({})",
        plan.base.steps(),
        steps / wall,
        engine.kind(),
        engine.device()
    ));
}

/// Merges shard folders into `out` (a run of the whole sweep): every manifest and part
/// checked, the divergence refusal as `run` has it, then the complete outputs; returns the
/// sweep the shards were cut from.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    csv: bool,
    observer: &dyn Observer,
) -> Result<(SweepPlan, Complete)> {
    // Claiming a shard's own folder would remove the table being merged.
    let same = |d: &Path| match (d.canonicalize(), out.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    if let Some(d) = dirs.iter().find(|d| same(d)) {
        return Err(Error::invalid(
            "--out",
            out.display(),
            &format!(
                "it is the shard folder {} being merged; choose another folder",
                d.display()
            ),
        ));
    }
    let out = OutDir::claim(out)?;
    let observer = Collecting::new(observer);
    let plan = crate::sweep::table::merge::merge_shards(dirs, &out.path, &observer)?;
    Manifest::write(&plan, Shard { index: 0, count: 1 }, &out.path)?;
    let source = FileSource::open(&plan, &out.join(PART))?;
    if let Some(report) = refused_divergence(&plan, &source, &observer)? {
        return Err(Error::Refused(format!("{report}; no results.json was written; set [sweep] allow_diverged = true to accept them")));
    }
    drop(source);
    let info = RunInfo {
        input_name: "the merged sweep (its canonical form)".into(),
        input_text: toml::to_string(&plan.file).unwrap_or_default(),
        backend: format!("merged from {} shard folders", dirs.len()),
        wall_s: None,
        stopped: None,
        warnings: observer.warnings(),
    };
    let complete = results::write_complete(&out.path, &plan, csv, &info)?;
    Ok((plan, complete))
}

/// What `--check` reports: the plan as validated, and its estimate.
pub struct Check {
    pub plan: CheckedPlan,
    pub estimate: Estimate,
}

/// `sweep --check --json`: the validated plan and its estimate (fields in the order the JSON
/// has always had them: sorted).
#[derive(Clone, Debug, Serialize)]
pub struct CheckedPlan {
    pub estimate: CheckedEstimate,
    pub file: String,
    pub fingerprint: String,
    pub groups: Vec<CheckedGroup>,
    pub instances_per_group: u32,
    pub ok: bool,
    pub random: Vec<CheckedRandom>,
    pub seed: u64,
    pub sensitivity: bool,
    pub shard: CheckedShard,
    pub stopping: bool,
    pub total_instances: u32,
    pub warnings: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckedEstimate {
    pub available_memory_bytes: Option<u64>,
    pub cpu_seconds: Option<f64>,
    pub disk_bytes: Option<u64>,
    pub disk_free_bytes: Option<u64>,
    pub instance_steps: f64,
    pub instances: u64,
    pub memory_bytes: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckedGroup {
    pub label: String,
    pub values: std::collections::BTreeMap<String, Option<f64>>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckedRandom {
    pub distribution: String,
    pub name: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckedShard {
    pub count: u32,
    pub index: u32,
    pub instances: u64,
}

impl CheckedPlan {
    fn of(s: &Sweep, shard: Shard, count: u64, e: &Estimate, warnings: Vec<String>) -> Self {
        let plan = &s.plan;
        CheckedPlan {
            estimate: CheckedEstimate {
                available_memory_bytes: e.available_bytes,
                cpu_seconds: e.seconds,
                disk_bytes: e.disk.map(|d| d.0),
                disk_free_bytes: e.disk.and_then(|d| d.1),
                instance_steps: e.instance_steps,
                instances: e.instances,
                memory_bytes: e.bytes,
            },
            file: s.input_name.clone(),
            fingerprint: plan.fingerprint.clone(),
            groups: plan
                .groups
                .iter()
                .map(|g| CheckedGroup {
                    label: g.label(),
                    values: g.values.iter().map(|(k, v)| (k.clone(), *v)).collect(),
                })
                .collect(),
            instances_per_group: plan.instances_per_group,
            ok: true,
            random: plan
                .random
                .iter()
                .map(|(n, d)| CheckedRandom {
                    distribution: d.to_string(),
                    name: n.clone(),
                })
                .collect(),
            seed: plan.seed,
            sensitivity: plan.sensitivity.is_some(),
            shard: CheckedShard {
                count: shard.count,
                index: shard.index,
                instances: count,
            },
            stopping: s.stopping.is_some(),
            total_instances: plan.total_instances(),
            warnings,
        }
    }
}
