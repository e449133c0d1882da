//! Monte Carlo and sensitivity sweeps: the sweep file, the validated plan and its sampling,
//! the outputs studies analyse, and running it.

pub mod estimate;
pub mod optimize;
pub mod outputs;
pub mod plan;
pub mod run;
pub mod schema;
pub mod sensitivity;
pub mod stopping;
pub mod stream;

pub use plan::{Shard, SweepPlan};

/// Reads and validates a sweep file.
pub fn load(path: &std::path::Path) -> crate::Result<SweepPlan> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::file(path.display(), e))?;
    SweepPlan::new(schema::parse(&text, &path.display().to_string())?)
}
