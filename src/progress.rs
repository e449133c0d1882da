//! What a long run tells whoever started it, and how they stop it: one `Observer` (ticks of
//! progress, lines worth showing, warnings, and a cancellation it is asked about between
//! batches), handed down to every stage. The CLI renders it as a bar, log lines or JSON lines
//! and raises its cancellation on SIGINT/SIGTERM; a host program (the Python package, a
//! service) implements it to show progress and stop a run.

use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use crate::error::{Error, Result};

/// Where a run stands within one stage (a sweep, a round, a search, a drill-ahead study).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Tick<'a> {
    /// What is running, in a few words ("sweep", "stopping round 3", "drill-ahead").
    pub stage: &'a str,
    /// Rods (instance runs) done and the stage's total; where a study stops early (a
    /// sequential search, holes leaving the seam) the total is its most.
    pub done: u64,
    pub total: u64,
    /// Rods whose state diverged so far in the stage.
    pub diverged: u64,
    /// The checkpointed chunks done and their count, where the stage writes them.
    pub chunk: Option<[u64; 2]>,
}

/// Watches a run and may stop it. Called from worker threads too, hence `Sync`; every method
/// has a default, so an observer implements only what it uses.
pub trait Observer: Sync {
    /// A stage's progress.
    fn tick(&self, _tick: &Tick) {}
    /// A line worth showing (a stage begun, a round's precision).
    fn say(&self, _line: &str) {}
    /// A warning, which the run's report also lists.
    fn warn(&self, _line: &str) {}
    /// Asked between batches (and chunks, rounds, sections): true stops the run with
    /// `Error::Cancelled`, leaving what an interrupted run leaves (no completion marker; a
    /// streamed sweep's checkpoint, from which `--resume` continues).
    fn cancelled(&self) -> bool {
        false
    }
}

/// The observer that shows nothing and never stops a run.
pub struct Quiet;

impl Observer for Quiet {}

/// `0` with its lines muted: ticks, warnings and cancellation pass, `say` does not (a
/// study's inner stages, whose lines would repeat the outer one's).
pub struct Muted<'a>(pub &'a dyn Observer);

impl Observer for Muted<'_> {
    fn tick(&self, tick: &Tick) {
        self.0.tick(tick)
    }
    fn warn(&self, line: &str) {
        self.0.warn(line)
    }
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

/// A cancellation any thread may raise (a signal handler, a host's stop button), as an
/// observer that shows nothing.
#[derive(Default)]
pub struct Cancel(AtomicBool);

impl Cancel {
    pub const fn new() -> Self {
        Cancel(AtomicBool::new(false))
    }
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

impl Observer for Cancel {
    fn cancelled(&self) -> bool {
        self.is_raised()
    }
}

/// `Err(Error::Cancelled)` once `observer` asks to stop.
pub fn check(observer: &dyn Observer) -> Result<()> {
    match observer.cancelled() {
        true => Err(Error::Cancelled),
        false => Ok(()),
    }
}

/// One call's share of a stage, as the engine reports it: rods it finished become ticks of
/// `name` (after the `offset` done before the call, of `total`), and the observer is asked
/// between batches whether to stop.
#[derive(Clone, Copy)]
pub struct Stage<'a> {
    pub observer: &'a dyn Observer,
    pub name: &'a str,
    pub offset: u64,
    pub total: u64,
    pub diverged: u64,
    pub chunk: Option<[u64; 2]>,
}

impl<'a> Stage<'a> {
    /// A stage of `total` rods, none done.
    pub fn new(observer: &'a dyn Observer, name: &'a str, total: u64) -> Self {
        Stage {
            observer,
            name,
            offset: 0,
            total,
            diverged: 0,
            chunk: None,
        }
    }

    /// A stage nobody watches or stops (a test's, a single rod's).
    pub fn quiet() -> Stage<'static> {
        Stage::new(&Quiet, "", 0)
    }

    /// A stage that `observer` may stop but whose rods it is told of by the caller (a
    /// search's look, a round): no ticks of its own.
    pub fn untracked(observer: &'a dyn Observer) -> Self {
        Stage::new(observer, "", 0)
    }

    /// This call has finished `done` rods (a stage without a name ticks nothing).
    pub fn done(&self, done: u64) {
        if self.name.is_empty() {
            return;
        }
        self.observer.tick(&Tick {
            stage: self.name,
            done: self.offset + done,
            total: self.total,
            diverged: self.diverged,
            chunk: self.chunk,
        });
    }

    pub fn check(&self) -> Result<()> {
        check(self.observer)
    }
}
