//! Monte Carlo and sensitivity sweeps: the sweep file, the validated plan and its sampling,
//! the outputs studies analyse, and running it.

pub mod convergence;
pub mod estimate;
pub mod optimize;
pub mod outputs;
pub mod plan;
pub mod results;
pub mod run;
pub mod schema;
pub mod sections;
pub mod sensitivity;
pub mod stopping;
pub mod stream;
pub mod table;

pub use plan::{Shard, SweepPlan};

/// Reads and validates a sweep file (its sections unchecked against a command: `load_for`).
pub fn load(path: &std::path::Path) -> crate::Result<SweepPlan> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::file(path.display(), e))?;
    SweepPlan::new(schema::parse(&text, &path.display().to_string())?)
}

/// Reads and validates a sweep file for the command `reader`, refusing the sections it does
/// not run before anything else (`sections::check`).
pub fn load_for(path: &std::path::Path, reader: sections::Reader) -> crate::Result<SweepPlan> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::file(path.display(), e))?;
    let file = schema::parse(&text, &path.display().to_string())?;
    sections::check(&file, reader)?;
    SweepPlan::new(file)
}
