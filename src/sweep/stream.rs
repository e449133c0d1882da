//! A fixed-size sweep (or shard) run in chunks that go straight to disk: each chunk's records
//! are written as a Parquet file in `OUT/checkpoint/` (atomically) and listed with its
//! checksum in `checkpoint/progress.json`, so nothing per instance stays in memory beyond the
//! chunk in flight, and a killed run continues from its last chunk (`--resume`). At the end the
//! chunks are joined into `OUT/instances.parquet`, with row groups on the same index
//! boundaries however the run was cut, so a resumed run writes the uninterrupted one's bytes.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::backend::Engine;
use crate::error::{Error, Result};
use crate::output::atomic;
use crate::progress::{Observer, Stage};
use crate::sweep::plan::{Shard, SweepPlan};
use crate::sweep::run;
use crate::sweep::table::manifest::{sha256_file, PART};
use crate::sweep::table::parquet::{TableReader, TableWriter, ROWS_PER_GROUP};
use crate::sweep::table::InstanceTable;

pub const CHECKPOINT: &str = "checkpoint";
const PROGRESS: &str = "progress.json";

/// A finished chunk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Chunk {
    first: u32,
    end: u32,
    file: String,
    sha256: String,
}

/// `checkpoint/progress.json`: whose run this is and what of it is done.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Progress {
    fingerprint: String,
    shard: Shard,
    first: u32,
    end: u32,
    chunk: u32,
    chunks: Vec<Chunk>,
}

/// What the run did.
pub struct Streamed {
    /// Instances run by this process (not those a resumed run found done).
    pub ran: u64,
    /// Instances found done in the checkpoint.
    pub resumed: u64,
    /// Seconds spent running chunks.
    pub wall_s: f64,
}

pub struct Options {
    pub shard: Shard,
    pub resume: bool,
    /// Instances per chunk (a resumed run keeps its first run's).
    pub chunk: u32,
}

fn checkpoint(out: &Path) -> PathBuf {
    out.join(CHECKPOINT)
}

/// Removes the checkpoint once the run's outputs are complete.
pub fn remove_checkpoint(out: &Path) -> Result<()> {
    let dir = checkpoint(out);
    match std::fs::remove_dir_all(&dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(Error::file(dir.display(), e)),
        _ => Ok(()),
    }
}

/// The progress a resumed run continues from, checked to be this sweep's and shard's; None
/// where there is none (a first run).
fn resumed_progress(
    plan: &SweepPlan,
    shard: Shard,
    range: &std::ops::Range<u32>,
    out: &Path,
) -> Result<Option<Progress>> {
    let path = checkpoint(out).join(PROGRESS);
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    let p: Progress = serde_json::from_str(&text).map_err(|e| {
        Error::file(
            path.display(),
            format!("refused: not a progress record: {e}"),
        )
    })?;
    if p.fingerprint != plan.fingerprint {
        return Err(Error::invalid(
            "--resume",
            out.display(),
            &format!(
                "it holds a run of the sweep with fingerprint {}, this sweep file and seed give {}; resume with the same file, or drop --resume to start over",
                p.fingerprint, plan.fingerprint
            ),
        ));
    }
    if p.shard != shard || (p.first, p.end) != (range.start, range.end) {
        return Err(Error::invalid(
            "--resume",
            out.display(),
            &format!(
                "it holds shard {}/{} (instances {}..{}), this run is shard {}/{} ({}..{})",
                p.shard.index,
                p.shard.count,
                p.first,
                p.end,
                shard.index,
                shard.count,
                range.start,
                range.end
            ),
        ));
    }
    Ok(Some(p))
}

/// Runs the shard's instances of `plan` on `engine` into `out/instances.parquet` by chunks;
/// `observer` is told the checks' warnings and the instances done so far (resumed ones
/// included), and may stop the run between batches: the chunks finished by then stay in the
/// checkpoint, from which `resume` continues.
pub fn run(
    plan: &SweepPlan,
    engine: &Engine,
    out: &Path,
    opts: &Options,
    observer: &dyn Observer,
) -> Result<Streamed> {
    let shard = opts.shard;
    let range = shard.range(plan.total_instances());
    // Every instance checked before any runs; none kept.
    for w in run::check_range(plan, range.clone())? {
        observer.warn(&w);
    }
    let dir = checkpoint(out);
    let resumed = match opts.resume {
        true => resumed_progress(plan, shard, &range, out)?,
        false => None,
    };
    if resumed.is_none() {
        remove_checkpoint(out)?;
    }
    atomic::ensure_dir(&dir)?;
    let mut state = resumed.unwrap_or(Progress {
        fingerprint: plan.fingerprint.clone(),
        shard,
        first: range.start,
        end: range.end,
        chunk: opts.chunk.max(1),
        chunks: vec![],
    });
    state.chunk = state.chunk.max(1);
    let step = state.chunk;
    // The chunks' places: from the range's start, `step` instances each.
    let on_grid = |c: &Chunk| {
        c.first >= range.start
            && (c.first - range.start).is_multiple_of(step)
            && c.end as u64 == (c.first as u64 + step as u64).min(range.end as u64)
    };
    // A listed chunk off that grid, or no longer matching its checksum, is run again (its rows
    // depend only on the seed and the indices).
    state.chunks.retain(|c| {
        let ok = on_grid(c) && sha256_file(&dir.join(&c.file)).is_ok_and(|h| h == c.sha256);
        if !ok {
            observer.warn(&format!(
                "checkpoint chunk {} does not match its checksum; running instances {}..{} again",
                c.file, c.first, c.end
            ));
        }
        ok
    });
    let done_before: u64 = state.chunks.iter().map(|c| (c.end - c.first) as u64).sum();
    let table = InstanceTable::new(plan);
    let start = std::time::Instant::now();
    let mut ran = 0u64;
    let mut diverged = 0u64;
    let chunks = (range.end - range.start).div_ceil(step) as u64;
    let total = (range.end - range.start) as u64;
    let mut first = range.start;
    while first < range.end {
        let end = (first as u64 + step as u64).min(range.end as u64) as u32;
        if state
            .chunks
            .iter()
            .any(|c| c.first == first && c.end == end)
        {
            first = end;
            continue;
        }
        let prepared = run::prepare_indices(plan, (first..end).collect())?;
        let offset = done_before + ran;
        let done_chunks = state.chunks.len() as u64;
        let stage = Stage {
            observer,
            name: "sweep",
            offset,
            total,
            diverged,
            chunk: Some([done_chunks, chunks]),
        };
        let records = run::run_prepared(plan, prepared, engine, &stage)?;
        diverged += records.iter().filter(|r| r.observables.diverged()).count() as u64;
        let file = format!("{first:010}-{end:010}.parquet");
        let mut w = TableWriter::create(&dir.join(&file), &table)?;
        // A row group's rows at a time: the chunk's records are the only copy held whole.
        for rows in records.chunks(ROWS_PER_GROUP as usize) {
            w.append(table.rows(rows))?;
        }
        w.finish()?;
        drop(records);
        state.chunks.push(Chunk {
            first,
            end,
            sha256: sha256_file(&dir.join(&file))?,
            file,
        });
        state.chunks.sort_by_key(|c| c.first);
        atomic::write_json(&dir.join(PROGRESS), &state)?;
        ran += (end - first) as u64;
        observer.tick(&crate::progress::Tick {
            stage: "sweep",
            done: done_before + ran,
            total,
            diverged,
            chunk: Some([state.chunks.len() as u64, chunks]),
        });
        first = end;
        crate::memory::release_freed_memory();
    }
    let wall_s = start.elapsed().as_secs_f64();
    join_chunks(&table, &dir, &state.chunks, &out.join(PART))?;
    Ok(Streamed {
        ran,
        resumed: done_before,
        wall_s,
    })
}

/// The chunks, in index order, as one table file.
fn join_chunks(table: &InstanceTable, dir: &Path, chunks: &[Chunk], dest: &Path) -> Result<()> {
    let mut w = TableWriter::create(dest, table)?;
    for c in chunks {
        let reader = TableReader::open(&dir.join(&c.file), table)?;
        for g in 0..reader.row_groups() {
            w.append(reader.read(g, None)?)?;
        }
    }
    w.finish()
}
