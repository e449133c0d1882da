//! Progress of a long run, as the library reports it: one `Tick` per step of work (a batch of
//! rods, a chunk, a round, a section), handed to whoever renders it (the CLI's bar, log lines
//! or JSON lines; `quiet` for none).

use serde::Serialize;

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

/// A progress sink; called from worker threads too.
pub type OnTick<'a> = dyn Fn(&Tick) + Sync + 'a;

/// The sink that shows nothing.
pub fn quiet(_: &Tick) {}
